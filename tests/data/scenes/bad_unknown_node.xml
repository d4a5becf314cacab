<Scene>
  <Separator>
    <Cube/>
    <Cuboid size="2"/>
  </Separator>
</Scene>
