<Scene>
  <Marker DEF="marker4" id="4"/>
  <MatrixTransform DEF="onMarker4"/>
  <Connect from="marker4.position" to="onMarker4.matrix"/>
</Scene>
