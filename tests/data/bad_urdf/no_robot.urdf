<?xml version="1.0"?>
<!-- Well-formed XML, but an SDF model rather than a URDF robot. -->
<sdf version="1.6">
  <model name="m"><link name="base"/></model>
</sdf>
