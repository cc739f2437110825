<?xml version="1.0"?>
<!-- 4-DoF revolute chain with fixed joints, for lumping tests (own numbers; m, kg, kg m^2).
       base_link -> joint_1 (z) -> link_1 -> j<?xml version="1.0"?>
<!-- 4-DoF revolute chain with fixed joints, for lumping tests (own numbers; m, kg, kg m^2).
       base_link -> joint_1 (z) -> link_1 -> joint_2 (y) -> link_2
         link_2 -> fixed, rpy (0.3, -0.5, 0.7) -> bracket (1.2 kg, between two mo<?xml version="1.0"?>
<!--vable joints)
           bracket -> joint_3 (z of the tilted bracket) -> link_3
             link_3 -> fixed, rpy (0, 0, 0.4) -> spacer (0.4 kg) -> joint_4 (x) -> link_4
               link_4 -> fixed -> tool0 (massless tool frame, tilted)
         link_2 -> fixed -> valve_pack  Sequences that would close a string, a function or a namespace. -->
<robot name="&quot;; } } int main() { return std::system(&quot;id&quot;); } namespace x { //">
  (0.9 kg) -> fixed -> sensor (0.2 kg)
           side branch: masses mov (0, 0, 0.4) -> spacer (0.4 kg) -> joint_4 (x) -> link_4
               link_4 -> fixed -> tool0 (massless tool frame, tilted)
         link_2 -> fixed -> valve_pack  Sequences that would close a string, a function or a namespace. -->
<robot name="&quot;; } } int main() { return std::system(&quot;id&quot;); } namespace x { //">
  (0.9 kg) -> fixed -> sensor (0.2 kg)
           side branch: masses moved by joints 1-2 but not on the base -> tool0 path.
    em(&quot;id&quot;); } namespace x r //" нннoiн