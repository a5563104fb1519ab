<?xml version="1.0"?>
<!-- Initial conditions of the bridge's landing scenario: a c172x on final
     approach 300 ft above a flat sea-level field, 60 kt, descending on a
     3 degree path, heading 280 degrees, engine running. -->
<initialize name="ic_c172x_approach">
  <latitude unit="DEG">  37.61  </latitude>
  <longitude unit="DEG"> -122.36 </longitude>
  <elevation unit="FT">    0.0  </elevation>
  <altitudeAGL unit="FT">  300.0 </altitudeAGL>
  <psi unit="DEG">       280.0  </psi>
  <vc unit="KTS">         60.0  </vc>
  <gamma unit="DEG">      -3.0  </gamma>
  <running>               -1    </running>
</initialize>
