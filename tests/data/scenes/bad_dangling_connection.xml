<Scene>
  <Marker DEF="marker4" id="4"/>
  <MatrixTransform DEF="onMarker4"/>
  <Cube/>
  <Connect from="marker4.pose" to="onMarker4.matrix"/>
  <Connect from="marker9.pose" to="onMarker4.matrix"/>
</Scene>
