<?xml version="1.0" encoding="utf-8"?>
<!-- Written for cdpr's tests: a translational (point-mass) body, the joint frame offset. -->
<bodies_system>
  <links>
    <link_rigid num="1" name="Point">
      <joint type="T_XYZ" q_initial="0.1 0.2 0.3"/>
      <physical>
        <mass>1.5</mass>
        <com_location>0 0 0</com_location>
        <end_location>0 0 0</end_location>
        <inertia ref="com"><Ixx>0</Ixx><Iyy>0</Iyy><Izz>0</Izz><Ixy>0</Ixy><Ixz>0</Ixz><Iyz>0</Iyz></inertia>
      </physical>
      <parent><num>0</num><location>0.4 0.3 0.2</location></parent>
    </link_rigid>
  </links>
</bodies_system>
