<Scene>
  <Marker DEF="marker4" id="4"/>
  <Transform DEF="lift"/>

  <Connect from="marker4.pose" to="lift.translation"/>
</Scene>
