<Scene>
  <Transform
     translation="0 0 one"/>
  <Cube/>
</Scene>
