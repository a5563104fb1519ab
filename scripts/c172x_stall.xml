<?xml version="1.0"?>
<!--
  Bridge scenario: a power-off stall and recovery in the c172x from level
  cruise at 3000 ft. Segments: cruise, power off and the nose raised
  progressively as the speed bleeds off, the stall (full aft elevator held
  for 4 s while the sink develops), recovery (nose down, full power), pull-out back
  to level flight, level flight on the autopilot's altitude hold.
  The stall segment starts at the stall-warning speed, 46 kt (about 10
  degrees of attack after this slow, pitch-held entry), and full aft stick
  held for 4 s takes the c172x model to about 15.6 degrees at 38 kt with
  the sink building; the model shows no wing drop.
-->
<runscript name="c172x power-off stall and recovery">
  <use aircraft="c172x" initialize="ic_c172x_cruise"/>
  <run start="0.0" end="70.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>
    <!-- When the recovery starts, s of sim time (set at the stall: 4 s later). -->
    <property value="1000"> bridge/recover-at-s </property>
    <!-- Climb rate commanded to the pull-out controller, ft/s. -->
    <property value="0"> bridge/hdot-cmd </property>
    <!-- The integral term of that controller (elevator, norm). -->
    <property value="0"> bridge/hdot-int </property>
    <!-- Pitch attitude the pilot holds before the stall, rad. -->
    <property value="0.017"> bridge/theta-cmd-rad </property>
    <!-- 1 while the pilot holds that attitude. -->
    <property value="0"> bridge/attitude-ctl </property>
    <!-- 1 while the pull-out controller flies the elevator. -->
    <property value="0"> bridge/pitch-ctl </property>

    <event name="cruise">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="fcs/mixture-cmd-norm" value="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="0.65"/>
      <set name="simulation/do_simple_trim" value="0"/>
      <!-- Wings held level by the autopilot's roll channel throughout. -->
      <set name="ap/attitude_hold" value="1"/>
      <notify>
        <property>velocities/vc-kts</property>
        <property>fcs/elevator-cmd-norm</property>
      </notify>
    </event>

    <event name="power off, nose up">
      <condition> simulation/sim-time-sec ge 8.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="fcs/throttle-cmd-norm" value="0.0" action="FG_RAMP" tc="2.0"/>
      <set name="bridge/theta-cmd-rad" value="0.26" action="FG_RAMP" tc="8.0"/>
      <set name="bridge/attitude-ctl" value="1"/>
      <notify>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <!-- Not a segment: the pilot holds the nose at the commanded pitch
         attitude (elevator 8 per rad of pitch error, 1.5 per rad/s of pitch
         rate, within full aft and 0.3 forward). -->
    <event name="attitude controller" continuous="true">
      <condition> bridge/attitude-ctl eq 1 </condition>
      <set name="fcs/elevator-cmd-norm">
        <function>
          <max>
            <value> -1.0 </value>
            <min>
              <value> 0.3 </value>
              <sum>
                <product>
                  <value> 8.0 </value>
                  <difference>
                    <property> attitude/theta-rad </property>
                    <property> bridge/theta-cmd-rad </property>
                  </difference>
                </product>
                <product>
                  <value> 1.5 </value>
                  <property> velocities/q-rad_sec </property>
                </product>
              </sum>
            </min>
          </max>
        </function>
      </set>
    </event>

    <event name="stall">
      <condition>
        bridge/segment eq 2
        velocities/vc-kts le 46.0
      </condition>
      <set name="bridge/segment" value="3"/>
      <set name="bridge/attitude-ctl" value="0"/>
      <set name="fcs/elevator-cmd-norm" value="-1.0" action="FG_RAMP" tc="1.0"/>
      <set name="bridge/recover-at-s">
        <function>
          <sum>
            <property> simulation/sim-time-sec </property>
            <value> 4.0 </value>
          </sum>
        </function>
      </set>
      <notify>
        <property>velocities/vc-kts</property>
        <property>aero/alpha-deg</property>
        <property>velocities/h-dot-fps</property>
      </notify>
    </event>

    <event name="recovery">
      <condition>
        bridge/segment eq 3
        simulation/sim-time-sec ge bridge/recover-at-s
      </condition>
      <set name="bridge/segment" value="4"/>
      <set name="fcs/elevator-cmd-norm" value="0.05" action="FG_RAMP" tc="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="1.0" action="FG_RAMP" tc="1.5"/>
      <notify>
        <property>velocities/vc-kts</property>
        <property>aero/alpha-deg</property>
        <property>velocities/h-dot-fps</property>
      </notify>
    </event>

    <event name="pull-out">
      <condition>
        bridge/segment eq 4
        velocities/vc-kts ge 62.0
      </condition>
      <set name="bridge/segment" value="5"/>
      <set name="bridge/hdot-int" value="0.0"/>
      <set name="bridge/pitch-ctl" value="1"/>
      <notify>
        <property>velocities/vc-kts</property>
        <property>velocities/h-dot-fps</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <!-- Not a segment: a PI controller of the climb rate on the elevator
         (pull when sinking faster than commanded), with pitch-rate damping,
         the elevator kept within -0.4 and 0.3. -->
    <event name="pull-out controller" continuous="true">
      <condition> bridge/pitch-ctl eq 1 </condition>
      <set name="bridge/hdot-int">
        <function>
          <sum>
            <property> bridge/hdot-int </property>
            <product>
              <value> 0.0001666667 </value> <!-- Ki 0.02 /(ft/s)/s times dt -->
              <difference>
                <property> velocities/h-dot-fps </property>
                <property> bridge/hdot-cmd </property>
              </difference>
            </product>
          </sum>
        </function>
      </set>
      <set name="fcs/elevator-cmd-norm">
        <function>
          <max>
            <value> -0.4 </value>
            <min>
              <value> 0.3 </value>
              <sum>
                <property> bridge/hdot-int </property>
                <product>
                  <value> 0.02 </value> <!-- Kp per ft/s -->
                  <difference>
                    <property> velocities/h-dot-fps </property>
                    <property> bridge/hdot-cmd </property>
                  </difference>
                </product>
                <product>
                  <value> 0.5 </value> <!-- pitch damping, per rad/s -->
                  <property> velocities/q-rad_sec </property>
                </product>
              </sum>
            </min>
          </max>
        </function>
      </set>
    </event>

    <event name="level flight">
      <condition>
        bridge/segment eq 5
        velocities/h-dot-fps ge -1.0
      </condition>
      <set name="bridge/segment" value="6"/>
      <set name="fcs/throttle-cmd-norm" value="0.65" action="FG_RAMP" tc="3.0"/>
      <!-- The autopilot's altitude hold takes over where the pull-out ended. -->
      <set name="bridge/pitch-ctl" value="0"/>
      <set name="ap/altitude_setpoint">
        <function>
          <property> position/h-agl-ft </property>
        </function>
      </set>
      <set name="ap/altitude_hold" value="1"/>
      <notify>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

  </run>
</runscript>
