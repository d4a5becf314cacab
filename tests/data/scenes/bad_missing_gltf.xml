<Scene>
  <Separator>
    <Transform scale="0.1 0.1 0.1"/>
    <Gltf file="no_such_model.gltf"/>
  </Separator>
</Scene>
