<?xml version="1.0"?>
<!-- Ends in the middle of an element: not well-formed. -->
<robot name="truncated">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/>
