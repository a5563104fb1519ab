<?xml version="1.0"?>
<!--
  Bridge scenario: rudder kicks in the c172x, trimmed at 3000 ft, 95 kt.
  Segments: cruise, rudder kick left (1.5 s), recover, rudder kick right
  (1.5 s), recover 2. The rudder (+0.6 = nose left in JSBSim) is hands-off
  the ailerons during a kick; each recovery is flown by a wing leveler.
-->
<runscript name="c172x rudder kicks">
  <use aircraft="c172x" initialize="ic_c172x_cruise"/>
  <run start="0.0" end="70.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>

    <event name="cruise">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="fcs/mixture-cmd-norm" value="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="0.65"/>
      <!-- Longitudinal trim (throttle, pitch trim, alpha): no start-up transient. -->
      <set name="simulation/do_simple_trim" value="0"/>
      <set name="ap/altitude_setpoint" value="3000.0"/>
      <set name="ap/heading_setpoint" value="0.0"/>
      <set name="ap/heading_hold" value="1"/>
      <!-- The recoveries use the autopilot's attitude hold as a gentle wing
           leveler: its gains (default 50/5/17 would slam the ailerons) are
           zeroed at each kick and ramped up at each recovery, so that the
           ailerons come in smoothly. -->
      <set name="ap/roll-pid-ki" value="0.3"/>
      <notify>
        <property>bridge/segment</property>
        <property>fcs/throttle-cmd-norm</property>
      </notify>
    </event>

    <!-- Not a segment: the altitude hold waits until its lagged altitude
         error has forgotten the first step (flown before the setpoint was
         set), or it would pitch the aircraft down at the start. -->
    <event name="engage altitude hold">
      <condition> simulation/sim-time-sec ge 5.0 </condition>
      <set name="ap/altitude_hold" value="1"/>
    </event>

    <event name="rudder kick left">
      <condition> simulation/sim-time-sec ge 15.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="ap/roll-pid-kp" value="0.0"/>
      <set name="ap/roll-pid-kd" value="0.0"/>
      <set name="ap/heading_hold" value="0"/>
      <set name="fcs/rudder-cmd-norm" value="0.6"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="recover">
      <condition> simulation/sim-time-sec ge 16.5 </condition>
      <set name="bridge/segment" value="3"/>
      <set name="fcs/rudder-cmd-norm" value="0.0"/>
      <set name="ap/attitude_hold" value="1"/>
      <set name="ap/roll-pid-kp" value="1.5" action="FG_RAMP" tc="2.0"/>
      <set name="ap/roll-pid-kd" value="1.0" action="FG_RAMP" tc="2.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/psi-deg</property>
        <property>attitude/phi-deg</property>
        <property>aero/beta-deg</property>
      </notify>
    </event>

    <event name="rudder kick right">
      <condition> simulation/sim-time-sec ge 40.0 </condition>
      <set name="bridge/segment" value="4"/>
      <set name="ap/roll-pid-kp" value="0.0"/>
      <set name="ap/roll-pid-kd" value="0.0"/>
      <set name="ap/attitude_hold" value="0"/>
      <set name="fcs/rudder-cmd-norm" value="-0.6"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="recover 2">
      <condition> simulation/sim-time-sec ge 41.5 </condition>
      <set name="bridge/segment" value="5"/>
      <set name="fcs/rudder-cmd-norm" value="0.0"/>
      <set name="ap/attitude_hold" value="1"/>
      <set name="ap/roll-pid-kp" value="1.5" action="FG_RAMP" tc="2.0"/>
      <set name="ap/roll-pid-kd" value="1.0" action="FG_RAMP" tc="2.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/psi-deg</property>
        <property>attitude/phi-deg</property>
        <property>aero/beta-deg</property>
      </notify>
    </event>

  </run>
</runscript>
