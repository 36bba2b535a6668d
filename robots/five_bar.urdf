<?xml version="1.0"?>
<!--
  Planar five-bar (2 DOF), a paratol test robot. Units: m, rad. All axes are parallel to z.
  Base revolutes mot1 at (-0.1, 0, 0) and mot2 at (0.1, 0, 0) (actuated), proximal links
  0.25 m, distal links 0.3 m. Every link frame has x along its link, so each next joint sits
  at (L, 0, 0); the origin yaws place the robot ASSEMBLED AT q = 0 with the tip at (0, 0.4, 0),
  elbows outward (elbow 1 to the left of the base, elbow 2 to the right).
  The distal pin is cut as in the Gepetto planar delta: branch 1 ends with the revolute `pin`
  to the small link `tip` (the platform); branch 2 ends with the fixed stub `distal_2_end`.
  One weld closure tip ~ distal_2_end (tolerances/five_bar.yaml); being planar, 3 of its 6 rows
  (z translation, x and y rotations) are redundant. Tip frame axes are parallel to the base at q = 0.
-->
<robot name="five_bar">
  <link name="base_link"/>
  <link name="proximal_1"/><link name="distal_1"/><link name="tip"/>
  <link name="proximal_2"/><link name="distal_2"/><link name="distal_2_end"/>
  <!-- actuated; proximal 1 at 122.2365 deg from +x at q = 0 -->
  <joint name="mot1" type="revolute">
    <parent link="base_link"/><child link="proximal_1"/>
    <origin xyz="-0.1 0 0" rpy="0 0 2.1334290157368936"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- passive elbow 1 -->
  <joint name="pass1" type="revolute">
    <parent link="proximal_1"/><child link="distal_1"/>
    <origin xyz="0.25 0 0" rpy="0 0 -1.4538633653325181"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- distal pin (compliant in the tolerance file); tip frame parallel to the base at q = 0 -->
  <joint name="pin" type="revolute">
    <parent link="distal_1"/><child link="tip"/>
    <origin xyz="0.3 0 0" rpy="0 0 -0.6795656504043756"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- actuated; proximal 2 at 57.7635 deg from +x at q = 0 -->
  <joint name="mot2" type="revolute">
    <parent link="base_link"/><child link="proximal_2"/>
    <origin xyz="0.1 0 0" rpy="0 0 1.0081636378528995"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- passive elbow 2 -->
  <joint name="pass2" type="revolute">
    <parent link="proximal_2"/><child link="distal_2"/>
    <origin xyz="0.25 0 0" rpy="0 0 1.4538633653325181"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- cut end of branch 2 at the tip, axes parallel to the base at q = 0 -->
  <joint name="distal_2_end_fix" type="fixed">
    <parent link="distal_2"/><child link="distal_2_end"/>
    <origin xyz="0.3 0 0" rpy="0 0 -2.4620270031854177"/>
  </joint>
</robot>
