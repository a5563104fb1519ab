<?xml version="1.0"?>
<!--
  Bridge scenario: pull-up and push-over in the c172x from a trimmed 95 kt
  cruise at 3000 ft. Segments: cruise, pull-up (1.8 g), push-over (0.3 g),
  level off (g eased back to level flight), cruise again on the autopilot.
-->
<runscript name="c172x pull-up and push-over">
  <use aircraft="c172x" initialize="ic_c172x_cruise"/>
  <run start="0.0" end="80.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>
    <!-- Load factor commanded to the scripted g controller; 0 = controller off. -->
    <property value="0"> bridge/nz-cmd </property>
    <!-- The integral term of the scripted g controller (elevator, norm). -->
    <property value="0"> bridge/nz-int </property>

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

    <!-- Not a segment: a PI controller of the load factor on the elevator,
         on while bridge/nz-cmd is positive (push when Nz is above the command). -->
    <event name="g controller" continuous="true">
      <condition> bridge/nz-cmd gt 0.0 </condition>
      <set name="bridge/nz-int">
        <function>
          <sum>
            <property> bridge/nz-int </property>
            <product>
              <value> 0.004166667 </value> <!-- Ki 0.5 /s times dt -->
              <difference>
                <property> accelerations/Nz </property>
                <property> bridge/nz-cmd </property>
              </difference>
            </product>
          </sum>
        </function>
      </set>
      <set name="fcs/elevator-cmd-norm">
        <function>
          <sum>
            <property> bridge/nz-int </property>
            <product>
              <value> 0.2 </value> <!-- Kp -->
              <difference>
                <property> accelerations/Nz </property>
                <property> bridge/nz-cmd </property>
              </difference>
            </product>
          </sum>
        </function>
      </set>
    </event>

    <!-- Not a segment: while the altitude hold is off its setpoint follows the
         altitude, so that it takes over without a jump when re-engaged. -->
    <event name="setpoint follows altitude" continuous="true">
      <condition> ap/altitude_hold eq 0 </condition>
      <set name="ap/altitude_setpoint">
        <function> <property> position/h-agl-ft </property> </function>
      </set>
    </event>

    <event name="pull-up">
      <condition> simulation/sim-time-sec ge 15.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="ap/altitude_hold" value="0"/>
      <set name="fcs/throttle-cmd-norm" value="1.0" action="FG_RAMP" tc="1.0"/>
      <set name="bridge/nz-cmd" value="1.8"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <event name="push-over">
      <condition> flight-path/gamma-deg ge 18.0 </condition>
      <set name="bridge/segment" value="3"/>
      <set name="bridge/nz-cmd" value="0.3"/>
      <notify>
        <property>bridge/segment</property>
        <property>accelerations/Nz</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <event name="level off">
      <condition>
        bridge/segment eq 3
        flight-path/gamma-deg le -4.0
      </condition>
      <set name="bridge/segment" value="4"/>
      <set name="fcs/throttle-cmd-norm" value="0.74" action="FG_RAMP" tc="2.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>accelerations/Nz</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <!-- Not a segment: during the level-off the load factor commanded is
         1 - 0.05 per degree of flight-path angle (an exponential return to
         level flight, time constant about 2 s). -->
    <event name="level-off guidance" continuous="true">
      <condition> bridge/segment eq 4 </condition>
      <set name="bridge/nz-cmd">
        <function>
          <difference>
            <value> 1.0 </value>
            <product>
              <value> 0.05 </value>
              <property> flight-path/gamma-deg </property>
            </product>
          </difference>
        </function>
      </set>
    </event>

    <event name="cruise 2">
      <condition>
        bridge/segment eq 4
        flight-path/gamma-deg ge -0.3
      </condition>
      <set name="bridge/segment" value="5"/>
      <set name="bridge/nz-cmd" value="0.0"/>
      <set name="ap/altitude_hold" value="1"/>
      <set name="fcs/elevator-cmd-norm" value="0.0" action="FG_RAMP" tc="3.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>position/h-agl-ft</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

  </run>
</runscript>
