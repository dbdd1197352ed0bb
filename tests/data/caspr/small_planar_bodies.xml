<?xml version="1.0" encoding="utf-8"?>
<!-- Written for cdpr's tests: a planar (x-z) single body, inertia given at the joint. -->
<bodies_system>
  <links>
    <link_rigid num="1" name="Planar">
      <joint type="PLANAR_XZ" q_initial="0.5 0.4 0.1"/>
      <physical>
        <mass>2.0</mass>
        <com_location>0.0 0.0 0.1</com_location>
        <end_location>0 0 0</end_location>
        <inertia ref="joint">
          <Ixx>0.05</Ixx><Iyy>0.06</Iyy><Izz>0.03</Izz><Ixy>0</Ixy><Ixz>0</Ixz><Iyz>0</Iyz>
        </inertia>
      </physical>
      <parent><num>0</num><location>0 0 0</location></parent>
    </link_rigid>
  </links>
</bodies_system>
