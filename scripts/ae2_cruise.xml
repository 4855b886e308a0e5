<?xml version="1.0"?>
<!--
  AE-2 cruise at 20 m/s, 100 m, trimmed by JSBSim's own trim, then 60 s hands off.
  Run from the repository root with the jsbsim command: root option ".", script scripts/ae2_cruise.xml
  (see the README for the exact command line).
  It writes ae2_cruise.csv (10 Hz) in the JSBSim root (JSBSim resolves output files there).
-->
<runscript xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://jsbsim.sf.net/JSBSimScript.xsd"
    name="AE-2 trimmed cruise">
  <use aircraft="ae2" initialize="cruise_20"/>
  <run start="0.0" end="60" dt="0.008333333333333333">
    <event name="Trim">
      <description>Full trim with JSBSim's trim: alpha, throttle and pitch trim (and the lateral controls)</description>
      <condition>simulation/sim-time-sec ge 0.0</condition>
      <set name="simulation/do_simple_trim" value="1"/>
      <notify>
        <property caption="alpha (deg)">aero/alpha-deg</property>
        <property caption="elevator (deg)">fcs/elevator-pos-deg</property>
        <property caption="throttle">fcs/throttle-cmd-norm</property>
      </notify>
    </event>
    <event name="Report">
      <condition>simulation/sim-time-sec ge 59.99</condition>
      <notify>
        <property caption="true airspeed (ft/s)">velocities/vt-fps</property>
        <property caption="height (ft)">position/h-agl-ft</property>
        <property caption="pitch (deg)">attitude/theta-deg</property>
      </notify>
    </event>
  </run>
  <output name="ae2_cruise.csv" type="CSV" rate="10">
    <property caption="t_s">simulation/sim-time-sec</property>
    <property caption="Vt_fps">velocities/vt-fps</property>
    <property caption="h_ft">position/h-agl-ft</property>
    <property caption="alpha_deg">aero/alpha-deg</property>
    <property caption="theta_deg">attitude/theta-deg</property>
    <property caption="elevator_deg">fcs/elevator-pos-deg</property>
    <property caption="throttle">fcs/throttle-cmd-norm</property>
  </output>
</runscript>
