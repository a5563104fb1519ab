<?xml version="1.0"?>
<!-- Initial conditions of the bridge's f16 jinking scenario: level flight
     at 5000 ft above flat ground, 350 kt calibrated, heading north, engine
     running. -->
<initialize name="ic_f16_jinks">
  <latitude unit="DEG">  36.20  </latitude>
  <longitude unit="DEG"> -115.00 </longitude>
  <elevation unit="FT">    0.0  </elevation>
  <altitudeAGL unit="FT"> 5000.0 </altitudeAGL>
  <psi unit="DEG">         0.0  </psi>
  <vc unit="KTS">        350.0  </vc>
  <gamma unit="DEG">       0.0  </gamma>
  <running>               -1    </running>
</initialize>
