<?xml version="1.0"?>
<!--
  Bridge scenario: taxiing the c172x on a sea-level runway, heading 280.
  Segments: holding on the brakes, throttle up and roll out, taxi straight
  at about 9 kt, a left turn onto 235, straight, a right turn back onto
  280, straight, braking, stopped.
-->
<runscript name="c172x taxi with turns">
  <use aircraft="c172x" initialize="ic_c172x_runway"/>
  <run start="0.0" end="64.0" dt="0.00833333333">

    <!-- The segment being flown (1, 2, ... in time order), for the reports. -->
    <property value="0"> bridge/segment </property>
    <!-- The heading the nose-wheel steering holds, deg. -->
    <property value="280"> bridge/taxi-heading-deg </property>
    <!-- 1 while the throttle holds the taxi speed. -->
    <property value="0"> bridge/speed-hold </property>

    <event name="hold on brakes">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="bridge/segment" value="1"/>
      <set name="fcs/mixture-cmd-norm" value="1.0"/>
      <set name="fcs/throttle-cmd-norm" value="0.0"/>
      <set name="fcs/flap-cmd-norm" value="0.0"/>
      <set name="fcs/left-brake-cmd-norm" value="1.0"/>
      <set name="fcs/right-brake-cmd-norm" value="1.0"/>
    </event>

    <event name="throttle up">
      <condition> simulation/sim-time-sec ge 4.0 </condition>
      <set name="bridge/segment" value="2"/>
      <set name="fcs/left-brake-cmd-norm" value="0.0"/>
      <set name="fcs/right-brake-cmd-norm" value="0.0"/>
      <set name="bridge/speed-hold" value="1"/>
      <notify>
        <property>velocities/vg-fps</property>
      </notify>
    </event>

    <!-- Not a segment: the throttle holds 15 ft/s (9 kt) over the ground,
         0.4 plus 0.1 per ft/s of speed deficit, kept within idle and full. -->
    <event name="taxi speed hold" continuous="true">
      <condition> bridge/speed-hold eq 1 </condition>
      <set name="fcs/throttle-cmd-norm">
        <function>
          <max>
            <value> 0.0 </value>
            <min>
              <value> 1.0 </value>
              <sum>
                <value> 0.4 </value>
                <product>
                  <value> 0.1 </value>
                  <difference>
                    <value> 15.0 </value>
                    <property> velocities/vg-fps </property>
                  </difference>
                </product>
              </sum>
            </min>
          </max>
        </function>
      </set>
    </event>

    <!-- Not a segment: steering onto the taxi heading by differential
         braking, as pilots of light aircraft do (the c172x's nose wheel
         barely steers it): the brake on the inside of the turn, 0.03 per
         degree of heading error, at most 0.35. Off once braking to a stop. -->
    <event name="differential braking" continuous="true">
      <condition> bridge/speed-hold eq 1 </condition>
      <set name="fcs/left-brake-cmd-norm">
        <function>
          <max>
            <value> 0.0 </value>
            <min>
              <value> 0.35 </value>
              <product>
                <value> 0.03 </value>
                <difference>
                  <property> attitude/psi-deg </property>
                  <property> bridge/taxi-heading-deg </property>
                </difference>
              </product>
            </min>
          </max>
        </function>
      </set>
      <set name="fcs/right-brake-cmd-norm">
        <function>
          <max>
            <value> 0.0 </value>
            <min>
              <value> 0.35 </value>
              <product>
                <value> 0.03 </value>
                <difference>
                  <property> bridge/taxi-heading-deg </property>
                  <property> attitude/psi-deg </property>
                </difference>
              </product>
            </min>
          </max>
        </function>
      </set>
    </event>

    <event name="taxi straight">
      <condition> velocities/vg-fps ge 12.0 </condition>
      <set name="bridge/segment" value="3"/>
      <notify>
        <property>velocities/vg-fps</property>
      </notify>
    </event>

    <event name="left turn onto 235">
      <condition> simulation/sim-time-sec ge 16.0 </condition>
      <set name="bridge/segment" value="4"/>
      <set name="bridge/taxi-heading-deg" value="235.0"/>
      <notify>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="straight on 235">
      <condition>
        bridge/segment eq 4
        attitude/psi-deg le 240.0
      </condition>
      <set name="bridge/segment" value="5"/>
      <notify>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="right turn onto 280">
      <condition> simulation/sim-time-sec ge 34.0 </condition>
      <set name="bridge/segment" value="6"/>
      <set name="bridge/taxi-heading-deg" value="280.0"/>
      <notify>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="straight on 280">
      <condition>
        bridge/segment eq 6
        attitude/psi-deg ge 275.0
      </condition>
      <set name="bridge/segment" value="7"/>
      <notify>
        <property>attitude/psi-deg</property>
      </notify>
    </event>

    <event name="braking">
      <condition> simulation/sim-time-sec ge 54.0 </condition>
      <set name="bridge/segment" value="8"/>
      <set name="bridge/speed-hold" value="0"/>
      <set name="fcs/throttle-cmd-norm" value="0.0"/>
      <set name="fcs/left-brake-cmd-norm" value="0.6" action="FG_RAMP" tc="1.0"/>
      <set name="fcs/right-brake-cmd-norm" value="0.6" action="FG_RAMP" tc="1.0"/>
      <notify>
        <property>velocities/vg-fps</property>
      </notify>
    </event>

    <event name="stopped">
      <condition>
        bridge/segment eq 8
        velocities/vg-fps le 0.5
      </condition>
      <set name="bridge/segment" value="9"/>
      <notify>
        <property>velocities/vg-fps</property>
      </notify>
    </event>

  </run>
</runscript>
