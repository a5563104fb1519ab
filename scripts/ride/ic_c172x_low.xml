<?xml version="1.0"?>
<!-- Initial conditions of the crash scenario (bridge run's ride tests): a
     c172x in level flight 300 ft above flat ground, 95 kt, heading north,
     engine running. -->
<initialize name="ic_c172x_low">
  <latitude unit="DEG">  37.70  </latitude>
  <longitude unit="DEG"> -122.10 </longitude>
  <elevation unit="FT">    0.0  </elevation>
  <altitudeAGL unit="FT">  300.0 </altitudeAGL>
  <psi unit="DEG">         0.0  </psi>
  <vc unit="KTS">         95.0  </vc>
  <gamma unit="DEG">       0.0  </gamma>
  <running>               -1    </running>
</initialize>
