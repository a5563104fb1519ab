<?xml version="1.0"?>
<!--
  Bridge scenario: control doublets in the c172x, trimmed at 3000 ft, 95 kt.
  Segments: cruise, an elevator doublet (-0.15 then +0.15, 1 s each), recover,
  an aileron doublet (+0.3 then -0.3, 1 s each), recover 2 (wing leveler).
-->
<runscript name="c172x doublets">
  <use aircraft="c172x" initialize="ic_c172x_cruise"/>
  <run start="0.0" end="80.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>

    <event name="cruise">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="fcs/mixture-cmd-norm" value="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="0.65"/>
      <!-- Longitudinal trim (throttle, pitch trim, alpha) so that the cruise
           starts without the start-up transient of the untrimmed IC. -->
      <set name="simulation/do_simple_trim" value="0"/>
      <set name="ap/altitude_setpoint" value="3000.0"/>
      <set name="ap/heading_setpoint" value="0.0"/>
      <set name="ap/heading_hold" value="1"/>
      <!-- The last recovery uses the autopilot's attitude hold as a gentle
           wing leveler: its gains (default 50/5/17 would slam the ailerons)
           start at zero and are ramped up, so that the ailerons come in
           smoothly. -->
      <set name="ap/roll-pid-kp" value="0.0"/>
      <set name="ap/roll-pid-ki" value="0.3"/>
      <set name="ap/roll-pid-kd" value="0.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>fcs/throttle-cmd-norm</property>
        <property>fcs/pitch-trim-cmd-norm</property>
      </notify>
    </event>

    <!-- Not a segment: the altitude hold waits until its lagged altitude
         error has forgotten the first step (flown before the setpoint was
         set), or it would pitch the aircraft down at the start. -->
    <event name="engage altitude hold">
      <condition> simulation/sim-time-sec ge 5.0 </condition>
      <set name="ap/altitude_hold" value="1"/>
    </event>

    <!-- Stick steps; the altitude hold stays on (it is slow and only trims
         out the altitude change). -->
    <event name="elevator doublet">
      <condition> simulation/sim-time-sec ge 20.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="fcs/elevator-cmd-norm" value="-0.15"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/q-rad_sec</property>
      </notify>
    </event>

    <!-- Not a segment: the second half of the elevator doublet. -->
    <event name="elevator doublet push">
      <condition> simulation/sim-time-sec ge 21.0 </condition>
      <set name="fcs/elevator-cmd-norm" value="0.15"/>
    </event>

    <event name="recover">
      <condition> simulation/sim-time-sec ge 22.0 </condition>
      <set name="bridge/segment" value="3"/>
      <set name="fcs/elevator-cmd-norm" value="0.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/q-rad_sec</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <!-- Wheel steps, the heading hold off so that it does not fight them. -->
    <event name="aileron doublet">
      <condition> simulation/sim-time-sec ge 45.0 </condition>
      <set name="bridge/segment" value="4"/>
      <set name="ap/heading_hold" value="0"/>
      <set name="fcs/aileron-cmd-norm" value="0.3"/>
      <notify>
        <property>bridge/segment</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <!-- Not a segment: the second half of the aileron doublet. -->
    <event name="aileron doublet reverse">
      <condition> simulation/sim-time-sec ge 46.0 </condition>
      <set name="fcs/aileron-cmd-norm" value="-0.3"/>
    </event>

    <event name="recover 2">
      <condition> simulation/sim-time-sec ge 47.0 </condition>
      <set name="bridge/segment" value="5"/>
      <set name="fcs/aileron-cmd-norm" value="0.0"/>
      <set name="ap/attitude_hold" value="1"/>
      <set name="ap/roll-pid-kp" value="1.5" action="FG_RAMP" tc="2.0"/>
      <set name="ap/roll-pid-kd" value="1.0" action="FG_RAMP" tc="2.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/phi-deg</property>
      </notify>
    </event>

  </run>
</runscript>
