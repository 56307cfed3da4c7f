<?xml version="1.0" encoding="utf-8"?>
<electric_engine name="rq4a_engine">
  <power unit="WATTS">10302.24177415918</power>
</electric_engine>
