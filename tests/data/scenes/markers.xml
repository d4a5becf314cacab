<?xml version="1.0" encoding="UTF-8"?>
<!-- Two markers: a checkered cube on marker 4, the glTF box (spinning) on
     marker 5, a label above marker 4. Used by tests/gfx/test_scene*.cpp and
     shown in docs/scene.md. -->
<Scene>
  <Camera projection="calibration" near="0.01" far="10"/>
  <DirectionalLight direction="0.3 0.5 0.8" intensity="1"/>

  <Marker DEF="marker4" id="4"/>
  <Marker DEF="marker5" id="5"/>

  <!-- A Switch shows its first child while the marker is seen. -->
  <Switch DEF="show4">
    <Separator>
      <MatrixTransform DEF="onMarker4"/>
      <Separator>
        <!-- stand on the printed face: lift by half the 6 cm edge -->
        <Transform translation="0 0 0.03" scale="0.06 0.06 0.06"/>
        <Material diffuse="1 0.55 0.1" texture="checker"/>
        <Cube DEF="cube"/>
      </Separator>
      <Transform translation="0 0 0.08"/>
      <Billboard>
        <Text string="marker 4" height="12"/>
      </Billboard>
    </Separator>
  </Switch>

  <Switch DEF="show5">
    <Separator>
      <MatrixTransform DEF="onMarker5"/>
      <!-- glTF is y-up: turn its up axis onto the marker's z -->
      <Transform translation="0 0 0.02" rotation="1 0 0 1.5707963" scale="0.04 0.04 0.04"/>
      <Gltf file="box.gltf" animation="spin"/>
    </Separator>
  </Switch>

  <Connect from="marker4.pose" to="onMarker4.matrix"/>
  <Connect from="marker4.visible" to="show4.whichChild"/>
  <Connect from="marker5.pose" to="onMarker5.matrix"/>
  <Connect from="marker5.visible" to="show5.whichChild"/>
</Scene>
