<?xml version="1.0"?>
<!--
  xmotion: the motion a rotation-only seat needs, as one text line per UDP
  datagram (FlightGear generic protocol). Written for the xmotion bridge
  (docs/design.md §12.2); the bridge's decoder checks every field.

  Install: copy this file into $FG_ROOT/Protocol/ and start FlightGear with
  the generic output option, as the README's "FlightGear" section gives it
  (generic=socket,out,60,127.0.0.1,5601,udp,xmotion), and the bridge with
  its source fgfs-generic:5601 (an XML comment cannot hold the options'
  double dashes, so they are not spelled out here).

  One line: XM1,t,p,q,r,ax,ay,az,phi,theta,psi,vkt,agl,wow,frozen
    t            /sim/time/elapsed-sec                   s
    p, q, r      body rates (roll, pitch, yaw)           deg/s
    ax, ay, az   specific force at the pilot, body axes  ft/s^2 (az about -32.2 at rest)
    phi, theta, psi  roll, pitch, true heading           deg
    vkt          indicated airspeed                      kt
    agl          altitude above ground                   ft
    wow          first gear unit carries weight          0/1
    frozen       /sim/freeze/master (paused)             0/1
  "XM1" is the layout's version tag; a line with another tag or another
  number of fields is refused.
-->
<PropertyList>
  <generic>
    <output>
      <binary_mode>false</binary_mode>
      <line_separator>newline</line_separator>
      <var_separator>,</var_separator>

      <chunk>
        <name>sim time (s), after the version tag</name>
        <type>double</type>
        <format>XM1,%.4f</format>
        <node>/sim/time/elapsed-sec</node>
      </chunk>
      <chunk>
        <name>p (deg/s)</name>
        <type>float</type>
        <format>%.5f</format>
        <node>/orientation/roll-rate-degps</node>
      </chunk>
      <chunk>
        <name>q (deg/s)</name>
        <type>float</type>
        <format>%.5f</format>
        <node>/orientation/pitch-rate-degps</node>
      </chunk>
      <chunk>
        <name>r (deg/s)</name>
        <type>float</type>
        <format>%.5f</format>
        <node>/orientation/yaw-rate-degps</node>
      </chunk>
      <chunk>
        <name>pilot x (ft/s^2)</name>
        <type>float</type>
        <format>%.5f</format>
        <node>/accelerations/pilot/x-accel-fps_sec</node>
      </chunk>
      <chunk>
        <name>pilot y (ft/s^2)</name>
        <type>float</type>
        <format>%.5f</format>
        <node>/accelerations/pilot/y-accel-fps_sec</node>
      </chunk>
      <chunk>
        <name>pilot z (ft/s^2)</name>
        <type>float</type>
        <format>%.5f</format>
        <node>/accelerations/pilot/z-accel-fps_sec</node>
      </chunk>
      <chunk>
        <name>roll (deg)</name>
        <type>float</type>
        <format>%.4f</format>
        <node>/orientation/roll-deg</node>
      </chunk>
      <chunk>
        <name>pitch (deg)</name>
        <type>float</type>
        <format>%.4f</format>
        <node>/orientation/pitch-deg</node>
      </chunk>
      <chunk>
        <name>heading (deg)</name>
        <type>float</type>
        <format>%.4f</format>
        <node>/orientation/heading-deg</node>
      </chunk>
      <chunk>
        <name>airspeed (kt)</name>
        <type>float</type>
        <format>%.3f</format>
        <node>/velocities/airspeed-kt</node>
      </chunk>
      <chunk>
        <name>altitude above ground (ft)</name>
        <type>float</type>
        <format>%.2f</format>
        <node>/position/altitude-agl-ft</node>
      </chunk>
      <chunk>
        <name>weight on wheels</name>
        <type>bool</type>
        <format>%d</format>
        <node>/gear/gear/wow</node>
      </chunk>
      <chunk>
        <name>frozen</name>
        <type>bool</type>
        <format>%d</format>
        <node>/sim/freeze/master</node>
      </chunk>
    </output>
  </generic>
</PropertyList>
