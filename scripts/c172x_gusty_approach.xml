<?xml version="1.0"?>
<!--
  Bridge scenario: a gusty crosswind approach and landing in the c172x, from
  300 ft at 60 kt with 20 degrees of flaps on a 3 degree path, wind from
  310 degrees at 15 kt (7.5 kt across runway 28 from the right) and light
  MIL-F-8785C (Dryden) turbulence. The turbulence is seeded, so every run
  is the same. Segments: approach in calm air, the wind and turbulence
  arrive, gusty approach, flare (idle), touchdown, braking, stopped.
-->
<runscript name="c172x gusty crosswind approach">
  <use aircraft="c172x" initialize="ic_c172x_approach"/>
  <run start="0.0" end="76.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>
    <!-- Climb rate commanded to the scripted pitch controller, ft/s. -->
    <property value="-5.3"> bridge/hdot-cmd </property>
    <!-- The integral term of that controller (elevator, norm). -->
    <property value="0"> bridge/hdot-int </property>
    <!-- The brakes go on 2 s after touchdown (once the nose wheel is down), s. -->
    <property value="1000"> bridge/brake-at-s </property>
    <!-- 1 while the pitch controller flies (approach and flare; here it
         flies the approach too, holding the path through the gusts). -->
    <property value="0"> bridge/pitch-ctl </property>

    <event name="approach in calm air">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="fcs/mixture-cmd-norm" value="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="0.4"/>
      <set name="fcs/flap-cmd-norm" value="0.667"/>
      <!-- Longitudinal trim on the IC's 3 degree path with the flaps out
           (in trim the flaps reach their command at once). -->
      <set name="simulation/do_simple_trim" value="1"/>
      <!-- Wings held level by the autopilot's attitude hold with gentle gains
           (the heading hold would bank at first: its lagged heading error
           still remembers the default setpoint of 0 from the first step). -->
      <set name="ap/roll-pid-kp" value="1.5"/>
      <set name="ap/roll-pid-ki" value="0.3"/>
      <set name="ap/roll-pid-kd" value="1.0"/>
      <set name="ap/attitude_hold" value="1"/>
      <!-- The turbulence's own random generator, seeded: the gusts are the
           same on every run. -->
      <set name="atmosphere/randomseed" value="28"/>
      <set name="bridge/pitch-ctl" value="1"/>
      <notify>
        <property>bridge/segment</property>
        <property>fcs/throttle-cmd-norm</property>
        <property>fcs/flap-pos-deg</property>
        <property>fcs/aileron-cmd-norm</property>
        <property>fcs/rudder-cmd-norm</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <event name="wind and turbulence">
      <condition> simulation/sim-time-sec ge 6.0 </condition>
      <set name="bridge/segment" value="2"/>
      <!-- Wind from 310 at 15 kt (25.3 ft/s), i.e. blowing towards 130:
           north -16.3 ft/s, east 19.4 ft/s, built up over 4 s. -->
      <set name="atmosphere/wind-north-fps" value="-16.3" action="FG_RAMP" tc="4.0"/>
      <set name="atmosphere/wind-east-fps" value="19.4" action="FG_RAMP" tc="4.0"/>
      <!-- Light turbulence: the MIL-F-8785C Dryden model (type 3), wind
           15 kt at 20 ft (25 ft/s: below 1000 ft the gusts' standard
           deviation is a tenth of it), exceedance curve 3. -->
      <set name="atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps" value="25.0"/>
      <set name="atmosphere/turbulence/milspec/severity" value="3"/>
      <set name="atmosphere/turb-type" value="3"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <event name="gusty approach">
      <condition> simulation/sim-time-sec ge 12.0 </condition>
      <set name="bridge/segment" value="3"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
        <property>atmosphere/total-wind-north-fps</property>
        <property>atmosphere/total-wind-east-fps</property>
      </notify>
    </event>

    <!-- Not a segment: a PI controller of the climb rate on the elevator
         (push when climbing faster than commanded), with pitch-rate damping, 3 degrees at 60 kt on the
         approach (-5.3 ft/s), the flare's schedule during the flare. -->
    <event name="pitch controller" continuous="true">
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
          <sum>
            <property> bridge/hdot-int </property>
            <product>
              <value> 0.03 </value> <!-- Kp per ft/s -->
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
        </function>
      </set>
    </event>

    <!-- Not a segment: the flare's climb-rate schedule, from the approach's
         sink down to 0.3 ft/s at touchdown (the wheels are 4.4 ft below the
         reference point). -->
    <event name="flare schedule" continuous="true">
      <condition> bridge/segment eq 4 </condition>
      <set name="bridge/hdot-cmd">
        <function>
          <difference>
            <value> -0.3 </value>
            <product>
              <value> 0.2 </value>
              <difference>
                <property> position/h-agl-ft </property>
                <value> 4.4 </value>
              </difference>
            </product>
          </difference>
        </function>
      </set>
    </event>

    <event name="flare">
      <condition> position/h-agl-ft le 20.0 </condition>
      <set name="bridge/segment" value="4"/>
      <set name="fcs/throttle-cmd-norm" value="0.0" action="FG_RAMP" tc="2.0"/>
      <set name="bridge/pitch-ctl" value="1"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
        <property>velocities/h-dot-fps</property>
      </notify>
    </event>

    <event name="touchdown">
      <condition> gear/wow ge 1 </condition>
      <set name="bridge/segment" value="5"/>
      <set name="bridge/pitch-ctl" value="0"/>
      <set name="bridge/brake-at-s">
        <function>
          <sum>
            <property> simulation/sim-time-sec </property>
            <value> 2.0 </value>
          </sum>
        </function>
      </set>
      <set name="fcs/elevator-cmd-norm" value="0.0" action="FG_RAMP" tc="4.0"/>
      <set name="fcs/flap-cmd-norm" value="0.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
        <property>velocities/h-dot-fps</property>
        <property>attitude/theta-deg</property>
      </notify>
    </event>

    <!-- Not a segment: keeps the runway heading with the rudder (and so the
         nose wheel) once on the ground, 0.04 per degree of heading error. -->
    <event name="runway steering" continuous="true">
      <condition> bridge/segment ge 5 </condition>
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

    <event name="braking">
      <condition>
        bridge/segment eq 5
        gear/unit[0]/WOW ge 1
        simulation/sim-time-sec ge bridge/brake-at-s
      </condition>
      <set name="bridge/segment" value="6"/>
      <set name="fcs/left-brake-cmd-norm" value="0.7" action="FG_RAMP" tc="1.0"/>
      <set name="fcs/right-brake-cmd-norm" value="0.7" action="FG_RAMP" tc="1.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <event name="stopped">
      <condition>
        bridge/segment eq 6
        velocities/vg-fps le 1.0
      </condition>
      <set name="bridge/segment" value="7"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vg-fps</property>
      </notify>
    </event>

  </run>
</runscript>
