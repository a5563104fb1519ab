<?xml version="1.0"?>
<runscript name="min">
  <use aircraft="c172x" initialize="ic_min"/>
  <run start="0" end="12.5" dt="0.0083333">
    <event name="roll"><condition>simulation/sim-time-sec ge 0.1</condition>
      <set name="bridge/segment" value="1"/></event>
    <event name="climb"><condition>velocities/vc-kts ge 55</condition>
      <set name="bridge/segment" value="2"/></event>
  </run>
</runscript>
