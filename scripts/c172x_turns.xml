<?xml version="1.0"?>
<!--
  Bridge scenario: coordinated turns in the c172x at 3000 ft.
  Segments: straight and level on the autopilot, a turn to the right onto
  090 (roll-in, steady turn, roll-out), straight again, a turn back to the
  left onto 330, and a last straight leg.
-->
<runscript name="c172x turns">
  <use aircraft="c172x" initialize="ic_c172x_cruise"/>
  <run start="0.0" end="120.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>

    <event name="straight and level">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="fcs/mixture-cmd-norm" value="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="0.65"/>
      <!-- Trim first, so the flight starts without the untrimmed initial
           conditions' start-up transient. -->
      <set name="simulation/do_simple_trim" value="0"/>
      <set name="ap/altitude_setpoint" value="3000.0"/>
      <set name="ap/heading_setpoint" value="0.0"/>
      <set name="ap/heading_hold" value="1"/>
    </event>

    <!-- Not a segment: the altitude hold waits until its lagged altitude
         error has forgotten the first step (flown before the setpoint was
         set), or it would pitch the aircraft down at the start. -->
    <event name="engage altitude hold">
      <condition> simulation/sim-time-sec ge 5.0 </condition>
      <set name="ap/altitude_hold" value="1"/>
    </event>

    <event name="right turn to 090">
      <condition> simulation/sim-time-sec ge 15.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="ap/heading_setpoint" value="90.0"/>
      <notify>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="straight after right turn">
      <condition> simulation/sim-time-sec ge 50.0 </condition>
      <set name="bridge/segment" value="3"/>
      <notify>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="left turn to 330">
      <condition> simulation/sim-time-sec ge 65.0 </condition>
      <set name="bridge/segment" value="4"/>
      <set name="ap/heading_setpoint" value="330.0"/>
      <notify>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="straight after left turn">
      <condition> simulation/sim-time-sec ge 105.0 </condition>
      <set name="bridge/segment" value="5"/>
      <notify>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

  </run>
</runscript>
