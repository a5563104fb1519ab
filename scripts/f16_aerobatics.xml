<?xml version="1.0"?>
<!--
  Bridge scenario: high-g aerobatics in the f16 from level flight at 15000 ft,
  400 kt. Segments: cruise, wind-up turn (left, to 5 g), roll out, loop (4.5 g),
  level off, aileron roll (360 deg left), cruise 2.
-->
<runscript name="f16 aerobatics">
  <use aircraft="f16" initialize="ic_f16_aerobatics"/>
  <run start="0.0" end="100.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>
    <!-- Scripted g controller: on/off, load factor commanded, integral term. -->
    <property value="0"> bridge/g-ctl </property>
    <property value="1"> bridge/nz-cmd </property>
    <property value="0"> bridge/nz-int </property>
    <!-- Scripted bank hold: on/off and bank commanded, deg. -->
    <property value="0"> bridge/bank-hold </property>
    <property value="0"> bridge/phi-cmd </property>
    <!-- Flight-path hold: the g command follows 1 - 0.1 per degree of climb. -->
    <property value="0"> bridge/fp-hold </property>
    <!-- Set once the loop (1) or the aileron roll (2) has been inverted. -->
    <property value="0"> bridge/inverted </property>
    <!-- Time the aileron roll starts, s. -->
    <property value="1000"> bridge/t-roll </property>

    <event name="cruise">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="gear/gear-cmd-norm" value="0"/>
      <set name="fcs/throttle-cmd-norm" value="0.4"/>
      <!-- Full trim (throttle, pitch trim, alpha, and the lateral axes). -->
      <set name="simulation/do_simple_trim" value="1"/>
      <notify>
        <property>bridge/segment</property>
        <property>fcs/throttle-cmd-norm</property>
        <property>velocities/mach</property>
      </notify>
    </event>

    <!-- Not a segment: the g controller, a pilot's PI loop around the
         f16's g-command fly-by-wire (stick feed-forward -0.12 per g). -->
    <event name="g controller" continuous="true">
      <condition> bridge/g-ctl eq 1 </condition>
      <set name="bridge/nz-int">
        <function>
          <sum>
            <property> bridge/nz-int </property>
            <product>
              <value> 0.000833333 </value> <!-- Ki 0.1 /s times dt -->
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
            <product>
              <value> -0.12 </value>
              <difference>
                <property> bridge/nz-cmd </property>
                <value> 1.0 </value>
              </difference>
            </product>
            <property> bridge/nz-int </property>
            <product>
              <value> 0.05 </value>
              <difference>
                <property> accelerations/Nz </property>
                <property> bridge/nz-cmd </property>
              </difference>
            </product>
          </sum>
        </function>
      </set>
    </event>

    <!-- Not a segment: the flight-path hold. -->
    <event name="flight-path hold" continuous="true">
      <condition> bridge/fp-hold eq 1 </condition>
      <set name="bridge/nz-cmd">
        <function>
          <difference>
            <value> 1.0 </value>
            <product>
              <value> 0.1 </value>
              <property> flight-path/gamma-deg </property>
            </product>
          </difference>
        </function>
      </set>
    </event>

    <!-- Not a segment: bank hold on the roll-rate-command stick, 0.01 per
         degree of bank error (a time constant of about 2 s), at most 0.3. -->
    <event name="bank hold" continuous="true">
      <condition> bridge/bank-hold eq 1 </condition>
      <set name="fcs/aileron-cmd-norm">
        <function>
          <max>
            <value> -0.3 </value>
            <min>
              <value> 0.3 </value>
              <product>
                <value> 0.01 </value>
                <difference>
                  <property> bridge/phi-cmd </property>
                  <property> attitude/phi-deg </property>
                </difference>
              </product>
            </min>
          </max>
        </function>
      </set>
    </event>

    <event name="wind-up turn">
      <condition> simulation/sim-time-sec ge 8.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="fcs/throttle-cmd-norm" value="0.5" action="FG_RAMP" tc="1.0"/>
      <set name="bridge/g-ctl" value="1"/>
      <set name="bridge/bank-hold" value="1"/>
      <set name="bridge/nz-cmd" value="5.0" action="FG_RAMP" tc="8.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <!-- Not a segment: in the (left) turn, the bank that keeps the nose on
         the horizon at the commanded load factor, -acos(1/n). -->
    <event name="turn bank" continuous="true">
      <condition> bridge/segment eq 2 </condition>
      <set name="bridge/phi-cmd">
        <function>
          <product>
            <value> -57.29578 </value>
            <acos>
              <quotient>
                <value> 1.0 </value>
                <property> bridge/nz-cmd </property>
              </quotient>
            </acos>
          </product>
        </function>
      </set>
    </event>

    <event name="roll out">
      <condition> simulation/sim-time-sec ge 22.0 </condition>
      <set name="bridge/segment" value="3"/>
      <set name="bridge/fp-hold" value="1"/>
      <set name="bridge/phi-cmd" value="0.0"/>
      <set name="fcs/throttle-cmd-norm" value="1.0" action="FG_RAMP" tc="1.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>accelerations/Nz</property>
        <property>attitude/phi-deg</property>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <event name="loop">
      <condition> simulation/sim-time-sec ge 28.0 </condition>
      <set name="bridge/segment" value="4"/>
      <set name="bridge/bank-hold" value="0"/>
      <set name="fcs/aileron-cmd-norm" value="0.0"/>
      <set name="bridge/fp-hold" value="0"/>
      <set name="bridge/nz-cmd" value="4.5" action="FG_RAMP" tc="1.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <!-- Not a segment: notes the top of the loop (inverted). -->
    <event name="loop inverted">
      <condition>
        bridge/segment eq 4
        attitude/roll-rad ge 1.5708
      </condition>
      <set name="bridge/inverted" value="1"/>
      <set name="fcs/throttle-cmd-norm" value="0.5" action="FG_RAMP" tc="1.0"/>
      <notify>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>
    <event name="loop inverted (left)">
      <condition>
        bridge/segment eq 4
        attitude/roll-rad le -1.5708
      </condition>
      <set name="bridge/inverted" value="1"/>
      <set name="fcs/throttle-cmd-norm" value="0.5" action="FG_RAMP" tc="1.0"/>
      <notify>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <event name="level off">
      <condition>
        bridge/segment eq 4
        bridge/inverted eq 1
        attitude/roll-rad lt 1.5
        attitude/roll-rad gt -1.5
        attitude/theta-deg ge -2.0
      </condition>
      <set name="bridge/segment" value="5"/>
      <set name="bridge/fp-hold" value="1"/>
      <set name="bridge/phi-cmd" value="0.0"/>
      <set name="bridge/bank-hold" value="1"/>
      <set name="bridge/t-roll">
        <function>
          <sum>
            <property> simulation/sim-time-sec </property>
            <value> 8.0 </value>
          </sum>
        </function>
      </set>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <event name="aileron roll">
      <condition> simulation/sim-time-sec ge bridge/t-roll </condition>
      <set name="bridge/segment" value="6"/>
      <set name="bridge/bank-hold" value="0"/>
      <set name="bridge/fp-hold" value="0"/>
      <!-- Stick released in pitch: the fly-by-wire holds the flight path. -->
      <set name="bridge/g-ctl" value="0"/>
      <set name="fcs/elevator-cmd-norm" value="0.0" action="FG_RAMP" tc="0.3"/>
      <set name="fcs/aileron-cmd-norm" value="-0.5" action="FG_RAMP" tc="0.3"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

    <!-- Not a segment: notes the inverted half of the roll. -->
    <event name="roll inverted">
      <condition>
        bridge/segment eq 6
        attitude/phi-deg le -150.0
      </condition>
      <set name="bridge/inverted" value="2"/>
    </event>

    <event name="cruise 2">
      <condition>
        bridge/segment eq 6
        bridge/inverted eq 2
        attitude/phi-deg le 30.0
        attitude/phi-deg ge 0.0
      </condition>
      <set name="bridge/segment" value="7"/>
      <!-- The bank hold rolls the last degrees out (stick -0.3 at 30 deg). -->
      <set name="bridge/bank-hold" value="1"/>
      <set name="bridge/nz-int" value="0.0"/>
      <set name="bridge/g-ctl" value="1"/>
      <set name="bridge/fp-hold" value="1"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
        <property>position/h-agl-ft</property>
      </notify>
    </event>

  </run>
</runscript>
