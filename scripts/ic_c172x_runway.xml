<?xml version="1.0"?>
<!-- Initial conditions of the bridge's scenarios: a c172x parked on the
     threshold of a sea-level runway, heading 280 degrees, engine running. -->
<initialize name="ic_c172x_runway">
  <latitude unit="DEG">  37.61  </latitude>
  <longitude unit="DEG"> -122.36 </longitude>
  <elevation unit="FT">    0.0  </elevation>
  <altitudeAGL unit="FT">  4.4  </altitudeAGL>
  <psi unit="DEG">       280.0  </psi>
  <theta unit="DEG">       0.0  </theta>
  <phi unit="DEG">         0.0  </phi>
  <ubody unit="FT/SEC">    0.0  </ubody>
  <vbody unit="FT/SEC">    0.0  </vbody>
  <wbody unit="FT/SEC">    0.0  </wbody>
  <running>               -1    </running>
</initialize>
