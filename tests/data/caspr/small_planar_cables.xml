<?xml version="1.0" encoding="utf-8"?>
<!-- Written for cdpr's tests: four cables, two ideal and two linear springs, in sets (one over a
     CASPR base_rotating_pulley). -->
<cables default_cable_set="springs">
  <cable_set id="springs">
    <cable_linear_spring name="c1" attachment_reference="com">
      <properties><K>20000</K><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <attachment><link>0</link><location>0 0 1</location></attachment>
        <attachment><link>1</link><location>-0.1 0 0.0</location></attachment>
      </attachments>
    </cable_linear_spring>
    <cable_linear_spring name="c2" attachment_reference="joint">
      <properties><K>30000</K><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <attachment><link>1</link><location>0.1 0 0.1</location></attachment>
        <attachment><link>0</link><location>1 0 1</location></attachment>
      </attachments>
    </cable_linear_spring>
    <cable_ideal name="c3" attachment_reference="joint">
      <properties><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <attachment><link>0</link><location>1 0 0</location></attachment>
        <attachment><link>1</link><location>0.1 0 -0.1</location></attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="c4" attachment_reference="joint">
      <properties><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <attachment><link>0</link><location>0 0 0</location></attachment>
        <attachment><link>1</link><location>-0.1 0 -0.1</location></attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
  <cable_set id="rotating">
    <cable_linear_spring name="c1" attachment_reference="com">
      <properties><K>20000</K><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <base_rotating_pulley><fixed_location>0 0 1</fixed_location><pulley_radius>0.05</pulley_radius><cable_entry_vector>0 0 2</cable_entry_vector></base_rotating_pulley>
        <attachment><link>1</link><location>-0.1 0 0.0</location></attachment>
      </attachments>
    </cable_linear_spring>
    <cable_linear_spring name="c2" attachment_reference="joint">
      <properties><K>30000</K><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <attachment><link>1</link><location>0.1 0 0.1</location></attachment>
        <attachment><link>0</link><location>1 0 1</location></attachment>
      </attachments>
    </cable_linear_spring>
    <cable_ideal name="c3" attachment_reference="joint">
      <properties><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <attachment><link>0</link><location>1 0 0</location></attachment>
        <attachment><link>1</link><location>0.1 0 -0.1</location></attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="c4" attachment_reference="joint">
      <properties><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <attachment><link>0</link><location>0 0 0</location></attachment>
        <attachment><link>1</link><location>-0.1 0 -0.1</location></attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
  <cable_set id="pulley">
    <cable_ideal name="routed" attachment_reference="joint">
      <properties><force_min>5</force_min><force_max>500</force_max></properties>
      <attachments>
        <attachment><link>0</link><location>0 0 1</location></attachment>
        <attachment><link>0</link><location>0 0 0.9</location></attachment>
        <attachment><link>1</link><location>0 0 0</location></attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
  <cable_set id="vsd">
    <cable_vsd_torsion_spring name="v" attachment_reference="joint"/>
  </cable_set>
  <cable_set id="no_max">
    <cable_ideal name="nomax" attachment_reference="joint">
      <properties><force_min>5</force_min></properties>
      <attachments>
        <attachment><link>0</link><location>0 0 1</location></attachment>
        <attachment><link>1</link><location>0 0 0</location></attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
</cables>
