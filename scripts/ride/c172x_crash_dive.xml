<?xml version="1.0"?>
<!--
  Ride scenario (not a scored flight; it lives in scripts/ride/ so that
  flights.toml does not list it): a c172x at 300 ft, 95 kt, flies level for
  8 s, then the stick goes fully forward and it dives into the ground. What
  `bridge run` must do with that is in docs/design.md §10.6: detect the
  crash, wash the seat out, park, reset the flight, re-engage.
  Segments: level, dive.
-->
<runscript name="c172x crash dive">
  <use aircraft="c172x" initialize="ic_c172x_low"/>
  <run start="0.0" end="600.0" dt="0.00833333333">

    <property value="0"> bridge/segment </property>

    <event name="level">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="fcs/mixture-cmd-norm" value="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="0.9"/>
    </event>

    <event name="dive">
      <condition> simulation/sim-time-sec ge 8.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="fcs/elevator-cmd-norm" value="1.0" action="FG_RAMP" tc="0.5"/>
    </event>

  </run>
</runscript>
