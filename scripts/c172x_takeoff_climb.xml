<?xml version="1.0"?>
<!--
  Bridge scenario: take-off and climb in the c172x.
  Segments (one per named event): holding on the brakes, the take-off roll at
  full power, rotation, the initial climb, and a climb held by the
  autopilot's altitude hold towards 1500 ft.
-->
<runscript name="c172x take-off and climb">
  <use aircraft="c172x" initialize="ic_c172x_runway"/>
  <run start="0.0" end="90.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>

    <event name="hold on brakes">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="fcs/mixture-cmd-norm" value="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="0.0"/>
      <set name="fcs/left-brake-cmd-norm" value="1.0"/>
      <set name="fcs/right-brake-cmd-norm" value="1.0"/>
      <set name="fcs/flap-cmd-norm" value="0.0"/>
    </event>

    <event name="take-off roll">
      <condition> simulation/sim-time-sec ge 6.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="fcs/left-brake-cmd-norm" value="0.0"/>
      <set name="fcs/right-brake-cmd-norm" value="0.0"/>
      <set name="fcs/throttle-cmd-norm" value="1.0" action="FG_RAMP" tc="1.5"/>
      <set name="ap/attitude_hold" value="1"/>
      <notify>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <!-- Not a segment: keeps the runway heading with the rudder while on the
         ground (a proportional control of 0.04 per degree of heading error). -->
    <event name="runway steering" continuous="true">
      <condition> gear/wow ge 1 </condition>
      <set name="fcs/rudder-cmd-norm">
        <function>
          <product>
            <value> 0.04 </value>
            <difference>
              <property> attitude/psi-deg </property>
              <value> 280.0 </value>
            </difference>
          </product>
        </function>
      </set>
    </event>

    <event name="rotate">
      <condition> velocities/vc-kts ge 55.0 </condition>
      <set name="bridge/segment" value="3"/>
      <set name="fcs/elevator-cmd-norm" value="-0.10" action="FG_RAMP" tc="1.0"/>
      <notify>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <event name="initial climb">
      <condition> position/h-agl-ft ge 40.0 </condition>
      <set name="bridge/segment" value="4"/>
      <set name="fcs/elevator-cmd-norm" value="-0.02" action="FG_RAMP" tc="2.0"/>
      <notify>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <event name="autopilot climb">
      <condition> position/h-agl-ft ge 150.0 </condition>
      <set name="bridge/segment" value="5"/>
      <set name="fcs/elevator-cmd-norm" value="0.0" action="FG_RAMP" tc="2.0"/>
      <set name="ap/altitude_setpoint" value="1500.0"/>
      <set name="ap/altitude_hold" value="1"/>
      <set name="ap/heading_setpoint" value="280.0"/>
      <set name="ap/heading_hold" value="1"/>
      <notify>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

  </run>
</runscript>
