<?xml version="1.0"?>
<electric_engine name="ae2ctl dummy">
  <!-- 0 W: exists only so that JSBSim's trim has a throttle (jsbsim-notes) -->
  <power unit="WATTS"> 0 </power>
</electric_engine>
