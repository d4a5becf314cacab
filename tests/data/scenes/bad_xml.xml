<Scene>
  <Separator>
    <Cube size="1">
  </Separator>
</Scene>
