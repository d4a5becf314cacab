<Scene>
  <Separator DEF="left">
    <Cube/>
  </Separator>
  <Separator>
    <USE node="rihgt"/>
  </Separator>
</Scene>
