<?xml version="1.0" encoding="UTF-8"?>
<!-- A handheld museum client (thesis ch. 7.4): hotspot name at the top, the
     red frame while a marker is seen, a progress bar, the ring inventory at
     the bottom, and a question dialog filled at run time. -->
<Ui>
  <Layout width="160" height="120">
    <MarkerFrame thickness="3" color="#ff0000"/>
    <Label id="hotspot" x="6" y="4" size="11" text="Mandora"/>
    <Progress id="progress" x="6" y="20" width="60" height="6" value="0.5"/>
    <Image id="key" x="142" y="4" src="key.png"/>
    <Ring id="inventory" x="80" y="100" rx="44" ry="8" radius="8" size="8">
      <Item text="L"/>
      <Item text="C"/>
      <Item image="key.png"/>
      <Item text="M"/>
    </Ring>
    <Dialog name="question" x="20" y="30" width="120" height="56" color="#202040e0">
      <Label id="title" x="4" y="2" size="10" text="{title}"/>
      <Label x="4" y="16" width="112" size="8" text="{body}"/>
      <Button id="ok" x="76" y="38" width="40" height="14" size="8" text="{ok}" focused="true"/>
    </Dialog>
  </Layout>
  <Layout width="320" height="240">
    <MarkerFrame thickness="4" color="#ff0000"/>
    <Label id="hotspot" x="8" y="6" size="16" text="Mandora"/>
    <Progress id="progress" x="8" y="30" width="120" height="8" value="0.5"/>
    <Image id="key" x="300" y="6" src="key.png"/>
    <Button id="map" x="250" y="4" width="44" height="20" size="12" text="Map"/>
    <Ring id="inventory" x="160" y="200" rx="90" ry="14" radius="13" size="11">
      <Item text="Lens"/>
      <Item text="Cam"/>
      <Item image="key.png"/>
      <Item text="Map"/>
      <Item text="Note"/>
    </Ring>
    <Profiler x="4" y="44" size="10"/>
    <Dialog name="question" x="40" y="50" width="240" height="120" color="#202040e0">
      <Label id="title" x="8" y="6" size="15" text="{title}"/>
      <Label x="8" y="32" width="224" size="12" text="{body}"/>
      <Button id="ok" x="150" y="90" width="80" height="22" size="12" text="{ok}" focused="true"/>
    </Dialog>
  </Layout>
  <Layout width="640" height="480">
    <MarkerFrame thickness="6" color="#ff0000"/>
    <Label id="hotspot" x="12" y="8" size="28" text="Mandora"/>
    <Progress id="progress" x="12" y="50" width="240" height="14" value="0.5"/>
    <Image id="key" x="620" y="8" src="key.png"/>
    <Ring id="inventory" x="320" y="420" rx="180" ry="28" radius="26" size="18">
      <Item text="Lens"/>
      <Item text="Camera"/>
      <Item image="key.png"/>
      <Item text="Map"/>
      <Item text="Note"/>
    </Ring>
    <Dialog name="question" x="80" y="100" width="480" height="240" color="#202040e0">
      <Label id="title" x="16" y="12" size="28" text="{title}"/>
      <Label x="16" y="60" width="448" size="20" text="{body}"/>
      <Button id="ok" x="320" y="190" width="140" height="36" size="20" text="{ok}" focused="true"/>
    </Dialog>
  </Layout>
  <Layout width="1280" height="720">
    <MarkerFrame thickness="8" color="#ff0000"/>
    <Label id="hotspot" x="20" y="12" size="40" text="Mandora"/>
    <Progress id="progress" x="20" y="70" width="400" height="20" value="0.5"/>
    <Image id="key" x="1250" y="12" src="key.png"/>
    <Ring id="inventory" x="640" y="640" rx="320" ry="40" radius="36" size="24">
      <Item text="Lens"/>
      <Item text="Camera"/>
      <Item image="key.png"/>
      <Item text="Map"/>
      <Item text="Note"/>
    </Ring>
    <Dialog name="question" x="240" y="160" width="800" height="400" color="#202040e0">
      <Label id="title" x="24" y="20" size="40" text="{title}"/>
      <Label x="24" y="90" width="752" size="28" text="{body}"/>
      <Button id="ok" x="560" y="320" width="200" height="52" size="28" text="{ok}" focused="true"/>
    </Dialog>
  </Layout>
</Ui>
