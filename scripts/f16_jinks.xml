<?xml version="1.0"?>
<!--
  Bridge scenario: low-level jinking in the f16 at 5000 ft, 350 kt, the
  weaving a fighter pilot flies to spoil a gunner's aim. Segments: cruise,
  break right (60 degrees of bank, level: 2 g), reverse left, reverse right,
  roll out, pull-up (3 g), push-over (0.3 g), level off.
-->
<runscript name="f16 low-level jinks">
  <use aircraft="f16" initialize="ic_f16_jinks"/>
  <run start="0.0" end="56.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>
    <!-- Scripted g controller: on/off, load factor commanded, integral term. -->
    <property value="0"> bridge/g-ctl </property>
    <property value="1"> bridge/nz-cmd </property>
    <property value="0"> bridge/nz-int </property>
    <!-- Scripted bank hold: on/off and bank commanded, deg. -->
    <property value="0"> bridge/bank-hold </property>
    <property value="0"> bridge/phi-cmd </property>
    <!-- Level hold: the g command that keeps the flight path level in a
         bank, (1 - 0.1 per degree of climb) / cos(bank), at most 4 g. -->
    <property value="0"> bridge/level-hold </property>

    <event name="cruise">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="gear/gear-cmd-norm" value="0"/>
      <set name="fcs/throttle-cmd-norm" value="0.4"/>
      <!-- Full trim (throttle, pitch trim, alpha, and the lateral axes). -->
      <set name="simulation/do_simple_trim" value="1"/>
      <set name="bridge/g-ctl" value="1"/>
      <set name="bridge/bank-hold" value="1"/>
      <set name="bridge/level-hold" value="1"/>
      <notify>
        <property>bridge/segment</property>
        <property>fcs/throttle-cmd-norm</property>
        <property>velocities/vc-kts</property>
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

    <!-- Not a segment: the level hold. -->
    <event name="level hold" continuous="true">
      <condition> bridge/level-hold eq 1 </condition>
      <set name="bridge/nz-cmd">
        <function>
          <min>
            <value> 4.0 </value>
            <quotient>
              <difference>
                <value> 1.0 </value>
                <product>
                  <value> 0.1 </value>
                  <property> flight-path/gamma-deg </property>
                </product>
              </difference>
              <max>
                <value> 0.25 </value>
                <cos>
                  <property> attitude/phi-rad </property>
                </cos>
              </max>
            </quotient>
          </min>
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

    <event name="break right">
      <condition> simulation/sim-time-sec ge 6.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="bridge/phi-cmd" value="60.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <event name="reverse left">
      <condition> simulation/sim-time-sec ge 14.0 </condition>
      <set name="bridge/segment" value="3"/>
      <set name="bridge/phi-cmd" value="-60.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/phi-deg</property>
        <property>accelerations/Nz</property>
      </notify>
    </event>

    <event name="reverse right">
      <condition> simulation/sim-time-sec ge 23.0 </condition>
      <set name="bridge/segment" value="4"/>
      <set name="bridge/phi-cmd" value="60.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/phi-deg</property>
        <property>accelerations/Nz</property>
      </notify>
    </event>

    <event name="roll out">
      <condition> simulation/sim-time-sec ge 32.0 </condition>
      <set name="bridge/segment" value="5"/>
      <set name="bridge/phi-cmd" value="0.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/phi-deg</property>
        <property>accelerations/Nz</property>
      </notify>
    </event>

    <event name="pull-up">
      <condition> simulation/sim-time-sec ge 40.0 </condition>
      <set name="bridge/segment" value="6"/>
      <set name="bridge/level-hold" value="0"/>
      <set name="bridge/nz-cmd" value="3.0" action="FG_RAMP" tc="1.0"/>
      <notify>
        <property>bridge/segment</property>
        <property>attitude/phi-deg</property>
        <property>flight-path/gamma-deg</property>
      </notify>
    </event>

    <event name="push-over">
      <condition> simulation/sim-time-sec ge 42.5 </condition>
      <set name="bridge/segment" value="7"/>
      <set name="bridge/nz-cmd" value="0.3" action="FG_RAMP" tc="1.5"/>
      <notify>
        <property>bridge/segment</property>
        <property>accelerations/Nz</property>
        <property>flight-path/gamma-deg</property>
      </notify>
    </event>

    <event name="level off">
      <condition>
        bridge/segment eq 7
        flight-path/gamma-deg le 3.0
      </condition>
      <set name="bridge/segment" value="8"/>
      <set name="bridge/level-hold" value="1"/>
      <notify>
        <property>bridge/segment</property>
        <property>accelerations/Nz</property>
        <property>flight-path/gamma-deg</property>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

  </run>
</runscript>
