<?xml version="1.0" encoding="utf-8"?>
<!-- Written for cdpr's tests: four cables to a point mass, one anchored off P. -->
<cables>
  <cable_set id="only">
    <cable_ideal name="1" attachment_reference="joint">
      <properties><force_min>1</force_min><force_max>100</force_max></properties>
      <attachments><attachment><link>0</link><location>0 0 1</location></attachment>
                   <attachment><link>1</link><location>0.05 0 0</location></attachment></attachments>
    </cable_ideal>
    <cable_ideal name="2" attachment_reference="joint">
      <properties><force_min>1</force_min><force_max>100</force_max></properties>
      <attachments><attachment><link>0</link><location>1 0 1</location></attachment>
                   <attachment><link>1</link><location>0 0 0</location></attachment></attachments>
    </cable_ideal>
    <cable_ideal name="3" attachment_reference="joint">
      <properties><force_min>1</force_min><force_max>100</force_max></properties>
      <attachments><attachment><link>0</link><location>1 1 1</location></attachment>
                   <attachment><link>1</link><location>0 0 0</location></attachment></attachments>
    </cable_ideal>
    <cable_ideal name="4" attachment_reference="joint">
      <properties><force_min>1</force_min><force_max>100</force_max></properties>
      <attachments><attachment><link>0</link><location>0 1 1</location></attachment>
                   <attachment><link>1</link><location>0 0 0</location></attachment></attachments>
    </cable_ideal>
  </cable_set>
</cables>
