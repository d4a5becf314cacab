<Scene>
  <Separator DEF="loop">
    <Cube/>
    <USE node="loop"/>
  </Separator>
</Scene>
