<?xml version="1.0" encoding="utf-8"?>
<!-- Written for cdpr's tests: two links (not supported). -->
<bodies_system>
  <links>
    <link_rigid num="1" name="a"><joint type="R_Z"/></link_rigid>
    <link_rigid num="2" name="b"><joint type="R_Z"/></link_rigid>
  </links>
</bodies_system>
