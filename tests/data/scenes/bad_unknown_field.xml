<Scene>
  <Material diffuse="1 0 0"/>

  <Cube sise="0.5"/>
</Scene>
