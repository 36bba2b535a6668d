<?xml version="1.0"?>
<!--
  IRSbot-2 (Corradi, Caro, Chablat, Cardou, ICRA 2014, Sec. IV), one spanning tree + 5 weld cuts.
  Reconstruction: docs/irsbot2_geometry.md (tags [S] stated, [D] derived, [A] assumed). Units: m, rad.
  Parameters [S]: a=50 b=83 d=106 e=3.342 f=80 g=166 p=50 L1=321 L2=452 (mm), alpha=pi/6,
  alpha_d=pi/4, beta=pi/2.

  Frames. F0 = base_link: origin at the base centre, x0 from leg 1 to leg 2, y0 normal to the
  motion plane, z0 up (the platform works at z < 0). `platform` frame at the platform centre P,
  axes parallel to F0 at the home pose. Home pose H: P = (0, 0, -0.5) m with
  leg1_q1 = -2.691492254028634 rad (-154.2111 deg), leg2_q1 = -0.4501003995611592 rad
  (-25.7889 deg) and EVERY other joint at 0. The actuated angle is the crank angle from +x0
  toward +z0 (a rotation about -y0), the q_i of irsbot2.md Sec. 3, so it can be compared
  with the closed-form inverse kinematics directly. The rpy of the passive crank joints
  (crank_end, par_base, par_end) hold the home crank angle, so those joints read 0 at H
  and the elbow frames (and everything after them) stay parallel to F0 there.

  Tree and cuts (frame numbers of irsbot2.md Sec. 2.3 in the comments below):
    leg i: base_link -> legi_q1 (1) -> legi_crank_end (2) -> elbow; base_link -> legi_par_base (3)
           -> legi_par_end (4) -> elbow copy. Cut 1: legi_par_cut_a (17) ~ legi_par_cut_b (18).
    distal link k of leg i: elbow -> legi_elbow_offset_k (5/11) -> legi_outer_ek (6/12)
           -> legi_inner_ek (7/13) -> link legi_distal_k -> legi_inner_pk (8/14)
           -> legi_outer_pk (9/15) -> platform side (10/16) -> platform offset (19/21).
    leg 1 link 1 carries `platform` (19); leg 1 link 2 ends in the stub leg1_distal_cut_b (21),
    welded to leg1_distal_cut_a (20) on the platform. Leg 2 link 1 ends in `leg2_platform` (19'),
    welded to `platform`; its link 2 closes on leg2_distal_cut_a (20') like leg 1.
    5 closures, all weld, listed in tolerances/irsbot2.yaml.

  Assumptions [A] (irsbot2.md Sec. 5) and what to change if the real drawings differ:
   A1 motion-plane normal y0, z0 up, planes P0 (base), Pp (platform), P1, P2 (elbow U
      centres) horizontal. If z0 points down: flip the signs of every z, of e and of alpha.
   A2 f points inward: U_e = E + (-s f, sigma g, e), U_p = P + (s p, sigma a, 0), with s = -1
      for leg 1, +1 for leg 2, sigma = +1 for link 1 (y > 0), -1 for link 2; the two distal
      links of a leg mirror each other about y = 0. For f outward change the x of the
      legi_elbow_offset_k origins to +s f (and redo the home angles: IK offset p - f).
   A3 U-joint axes: outer axis a1 = (-s cos alpha_d, 0, sin alpha_d) (in the motion plane,
      45 deg above horizontal, pointing up-inward), inner axis a2 = unit(a1 x l) at H
      (beta = pi/2, normal to the link). To change: the <axis> of legi_outer_* / legi_inner_*.
   A4 actuated joint = joint 1 (the base pivot of the crank at distance b from O).
   A5 working mode "elbows outward" (m = (-1, +1) in the IK); the home angles above.
   A6 fixed parallelogram side w = (s cos alpha, 0, sin alpha), outward-up: the origin of
      legi_par_base (B' = B + d w) and of legi_par_cut_a_fix (d w).
   A7 frames 10, 16-21: 10/16 are identity fixed frames on the platform side of the
      platform U, 17/18 the parallelogram cut ends, 19/21 the platform offsets, 20 the
      identity cut end on the platform. Geometric errors sit on 5, 8, 11, 14, 19, 21 as in
      the paper; e = 3.342 mm is a plain z offset of the elbow U centres.
  Limits: passive joints +-pi (never reached); actuators [-4.2, 1.0] rad (the workspace of
  the tolerance file needs q1 in [-229.3, -87.9] deg, q2 in [-87.9, 49.3] deg).
  Numbers are written at full precision; what was checked, and the values, are in robots/EXPECTED.md.
-->
<robot name="irsbot2">
  <link name="base_link"/>
  <link name="platform"/>
  <link name="leg1_crank"/>
  <link name="leg1_elbow"/>
  <link name="leg1_par_crank"/>
  <link name="leg1_elbow_copy"/>
  <link name="leg1_par_cut_a"/>
  <link name="leg1_par_cut_b"/>
  <link name="leg1_elbow_u_1"/>
  <link name="leg1_cross_e1"/>
  <link name="leg1_distal_1"/>
  <link name="leg1_cross_p1"/>
  <link name="leg1_platform_side_1"/>
  <link name="leg1_platform_mount_1"/>
  <link name="leg1_distal_cut_a"/>
  <link name="leg1_elbow_u_2"/>
  <link name="leg1_cross_e2"/>
  <link name="leg1_distal_2"/>
  <link name="leg1_cross_p2"/>
  <link name="leg1_platform_side_2"/>
  <link name="leg1_platform_mount_2"/>
  <link name="leg1_distal_cut_b"/>
  <link name="leg2_crank"/>
  <link name="leg2_elbow"/>
  <link name="leg2_par_crank"/>
  <link name="leg2_elbow_copy"/>
  <link name="leg2_par_cut_a"/>
  <link name="leg2_par_cut_b"/>
  <link name="leg2_elbow_u_1"/>
  <link name="leg2_cross_e1"/>
  <link name="leg2_distal_1"/>
  <link name="leg2_cross_p1"/>
  <link name="leg2_platform_side_1"/>
  <link name="leg2_platform_mount_1"/>
  <link name="leg2_platform"/>
  <link name="leg2_distal_cut_a"/>
  <link name="leg2_elbow_u_2"/>
  <link name="leg2_cross_e2"/>
  <link name="leg2_distal_2"/>
  <link name="leg2_cross_p2"/>
  <link name="leg2_platform_side_2"/>
  <link name="leg2_platform_mount_2"/>
  <link name="leg2_distal_cut_b"/>

  <!-- ===== leg 1 (s = -1): proximal parallelogram, frames 1-4, 17, 18 ===== -->
  <!-- frame 1, ACTUATED: q = angle of the crank from +x0 toward +z0 (rotation about -y0), home -2.691492254028634 rad -->
  <joint name="leg1_q1" type="revolute">
    <parent link="base_link"/><child link="leg1_crank"/>
    <origin xyz="-0.083 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-4.2" upper="1.0" effort="0" velocity="0"/>
  </joint>
  <!-- frame 2: crank end E; rpy undoes the home crank angle so the elbow frame is parallel to F0 at H -->
  <joint name="leg1_crank_end" type="revolute">
    <parent link="leg1_crank"/><child link="leg1_elbow"/>
    <origin xyz="0.321 0 0" rpy="0 -2.691492254028634 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 3: passive crank base B' = B + d w; rpy = home crank angle, so this joint reads q - q_home -->
  <joint name="leg1_par_base" type="revolute">
    <parent link="base_link"/><child link="leg1_par_crank"/>
    <origin xyz="-0.1747986928011505 0 0.05299999999999999" rpy="0 2.691492254028634 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 4: passive crank end E' (the parallelogram is cut here) -->
  <joint name="leg1_par_end" type="revolute">
    <parent link="leg1_par_crank"/><child link="leg1_elbow_copy"/>
    <origin xyz="0.321 0 0" rpy="0 -2.691492254028634 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 17: cut 1a, the elbow's copy of frame 4 (E + d w) -->
  <joint name="leg1_par_cut_a_fix" type="fixed">
    <parent link="leg1_elbow"/><child link="leg1_par_cut_a"/>
    <origin xyz="-0.09179869280115051 0 0.05299999999999999" rpy="0 0 0"/>
  </joint>
  <!-- frame 18: cut 1b, identity after joint 4 -->
  <joint name="leg1_par_cut_b_fix" type="fixed">
    <parent link="leg1_elbow_copy"/><child link="leg1_par_cut_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- leg 1 distal link 1 (sigma = +1): frames 5-10 -->
  <!-- frame 5: elbow -> elbow U centre, (-s f, sigma g, e); geometric error here -->
  <joint name="leg1_elbow_offset_1" type="fixed">
    <parent link="leg1_elbow"/><child link="leg1_elbow_u_1"/>
    <origin xyz="0.08 0.166 0.003342" rpy="0 0 0"/>
  </joint>
  <!-- frame 6: outer (compliant) axis a1 of the elbow U -->
  <joint name="leg1_outer_e1" type="revolute">
    <parent link="leg1_elbow_u_1"/><child link="leg1_cross_e1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.7071067811865476 0 0.7071067811865475"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 7: inner axis a2 = unit(a1 x l) of the elbow U; the distal link frame origin is U_e -->
  <joint name="leg1_inner_e1" type="revolute">
    <parent link="leg1_cross_e1"/><child link="leg1_distal_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.18484865636290132 0.965226371625672 -0.18484865636290135"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 8: inner axis of the platform U at U_p, end of the distal link (L2 = 452 mm) -->
  <joint name="leg1_inner_p1" type="revolute">
    <parent link="leg1_distal_1"/><child link="leg1_cross_p1"/>
    <origin xyz="0.24202950021649622 -0.116 -0.3636890444115041" rpy="0 0 0"/>
    <axis xyz="0.18484865636290132 0.965226371625672 -0.18484865636290135"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 9: outer (compliant) axis a1 of the platform U -->
  <joint name="leg1_outer_p1" type="revolute">
    <parent link="leg1_cross_p1"/><child link="leg1_platform_side_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.7071067811865476 0 0.7071067811865475"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 10: fixed on the platform (the paper's re-aligned frame; identity here) -->
  <joint name="leg1_platform_mount_1_fix" type="fixed">
    <parent link="leg1_platform_side_1"/><child link="leg1_platform_mount_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- frame 19: platform centre P via link 1, (-s p, -a, 0); geometric error here -->
  <joint name="leg1_platform_offset_1" type="fixed">
    <parent link="leg1_platform_mount_1"/><child link="platform"/>
    <origin xyz="0.05 -0.05 0" rpy="0 0 0"/>
  </joint>
  <!-- frame 20: cut 2a, identity at P -->
  <joint name="leg1_distal_cut_a_fix" type="fixed">
    <parent link="platform"/><child link="leg1_distal_cut_a"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- leg 1 distal link 2 (sigma = -1): frames 11-16 -->
  <!-- frame 11: elbow -> elbow U centre, (-s f, sigma g, e); geometric error here -->
  <joint name="leg1_elbow_offset_2" type="fixed">
    <parent link="leg1_elbow"/><child link="leg1_elbow_u_2"/>
    <origin xyz="0.08 -0.166 0.003342" rpy="0 0 0"/>
  </joint>
  <!-- frame 12: outer (compliant) axis a1 of the elbow U -->
  <joint name="leg1_outer_e2" type="revolute">
    <parent link="leg1_elbow_u_2"/><child link="leg1_cross_e2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.7071067811865476 0 0.7071067811865475"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 13: inner axis a2 = unit(a1 x l) of the elbow U; the distal link frame origin is U_e -->
  <joint name="leg1_inner_e2" type="revolute">
    <parent link="leg1_cross_e2"/><child link="leg1_distal_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.18484865636290132 0.965226371625672 0.18484865636290135"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 14: inner axis of the platform U at U_p, end of the distal link (L2 = 452 mm) -->
  <joint name="leg1_inner_p2" type="revolute">
    <parent link="leg1_distal_2"/><child link="leg1_cross_p2"/>
    <origin xyz="0.24202950021649622 0.116 -0.3636890444115041" rpy="0 0 0"/>
    <axis xyz="-0.18484865636290132 0.965226371625672 0.18484865636290135"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 15: outer (compliant) axis a1 of the platform U -->
  <joint name="leg1_outer_p2" type="revolute">
    <parent link="leg1_cross_p2"/><child link="leg1_platform_side_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.7071067811865476 0 0.7071067811865475"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 16: fixed on the platform (the paper's re-aligned frame; identity here) -->
  <joint name="leg1_platform_mount_2_fix" type="fixed">
    <parent link="leg1_platform_side_2"/><child link="leg1_platform_mount_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- frame 21: cut 2b, platform centre via link 2, (-s p, +a, 0); geometric error here -->
  <joint name="leg1_platform_offset_2" type="fixed">
    <parent link="leg1_platform_mount_2"/><child link="leg1_distal_cut_b"/>
    <origin xyz="0.05 0.05 0" rpy="0 0 0"/>
  </joint>

  <!-- ===== leg 2 (s = +1): proximal parallelogram, frames 1-4, 17, 18 ===== -->
  <!-- frame 1, ACTUATED: q = angle of the crank from +x0 toward +z0 (rotation about -y0), home -0.4501003995611592 rad -->
  <joint name="leg2_q1" type="revolute">
    <parent link="base_link"/><child link="leg2_crank"/>
    <origin xyz="0.083 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-4.2" upper="1.0" effort="0" velocity="0"/>
  </joint>
  <!-- frame 2: crank end E; rpy undoes the home crank angle so the elbow frame is parallel to F0 at H -->
  <joint name="leg2_crank_end" type="revolute">
    <parent link="leg2_crank"/><child link="leg2_elbow"/>
    <origin xyz="0.321 0 0" rpy="0 -0.4501003995611592 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 3: passive crank base B' = B + d w; rpy = home crank angle, so this joint reads q - q_home -->
  <joint name="leg2_par_base" type="revolute">
    <parent link="base_link"/><child link="leg2_par_crank"/>
    <origin xyz="0.1747986928011505 0 0.05299999999999999" rpy="0 0.4501003995611592 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 4: passive crank end E' (the parallelogram is cut here) -->
  <joint name="leg2_par_end" type="revolute">
    <parent link="leg2_par_crank"/><child link="leg2_elbow_copy"/>
    <origin xyz="0.321 0 0" rpy="0 -0.4501003995611592 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 17: cut 1a, the elbow's copy of frame 4 (E + d w) -->
  <joint name="leg2_par_cut_a_fix" type="fixed">
    <parent link="leg2_elbow"/><child link="leg2_par_cut_a"/>
    <origin xyz="0.09179869280115051 0 0.05299999999999999" rpy="0 0 0"/>
  </joint>
  <!-- frame 18: cut 1b, identity after joint 4 -->
  <joint name="leg2_par_cut_b_fix" type="fixed">
    <parent link="leg2_elbow_copy"/><child link="leg2_par_cut_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- leg 2 distal link 1 (sigma = +1): frames 5-10 -->
  <!-- frame 5: elbow -> elbow U centre, (-s f, sigma g, e); geometric error here -->
  <joint name="leg2_elbow_offset_1" type="fixed">
    <parent link="leg2_elbow"/><child link="leg2_elbow_u_1"/>
    <origin xyz="-0.08 0.166 0.003342" rpy="0 0 0"/>
  </joint>
  <!-- frame 6: outer (compliant) axis a1 of the elbow U -->
  <joint name="leg2_outer_e1" type="revolute">
    <parent link="leg2_elbow_u_1"/><child link="leg2_cross_e1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.7071067811865476 0 0.7071067811865475"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 7: inner axis a2 = unit(a1 x l) of the elbow U; the distal link frame origin is U_e -->
  <joint name="leg2_inner_e1" type="revolute">
    <parent link="leg2_cross_e1"/><child link="leg2_distal_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.18484865636290132 -0.965226371625672 0.18484865636290135"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 8: inner axis of the platform U at U_p, end of the distal link (L2 = 452 mm) -->
  <joint name="leg2_inner_p1" type="revolute">
    <parent link="leg2_distal_1"/><child link="leg2_cross_p1"/>
    <origin xyz="-0.24202950021649622 -0.116 -0.3636890444115041" rpy="0 0 0"/>
    <axis xyz="0.18484865636290132 -0.965226371625672 0.18484865636290135"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 9: outer (compliant) axis a1 of the platform U -->
  <joint name="leg2_outer_p1" type="revolute">
    <parent link="leg2_cross_p1"/><child link="leg2_platform_side_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.7071067811865476 0 0.7071067811865475"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 10: fixed on the platform (the paper's re-aligned frame; identity here) -->
  <joint name="leg2_platform_mount_1_fix" type="fixed">
    <parent link="leg2_platform_side_1"/><child link="leg2_platform_mount_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- frame 19: platform centre P via link 1, (-s p, -a, 0); geometric error here; closes on `platform` -->
  <joint name="leg2_platform_offset_1" type="fixed">
    <parent link="leg2_platform_mount_1"/><child link="leg2_platform"/>
    <origin xyz="-0.05 -0.05 0" rpy="0 0 0"/>
  </joint>
  <!-- frame 20: cut 2a, identity at P -->
  <joint name="leg2_distal_cut_a_fix" type="fixed">
    <parent link="leg2_platform"/><child link="leg2_distal_cut_a"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- leg 2 distal link 2 (sigma = -1): frames 11-16 -->
  <!-- frame 11: elbow -> elbow U centre, (-s f, sigma g, e); geometric error here -->
  <joint name="leg2_elbow_offset_2" type="fixed">
    <parent link="leg2_elbow"/><child link="leg2_elbow_u_2"/>
    <origin xyz="-0.08 -0.166 0.003342" rpy="0 0 0"/>
  </joint>
  <!-- frame 12: outer (compliant) axis a1 of the elbow U -->
  <joint name="leg2_outer_e2" type="revolute">
    <parent link="leg2_elbow_u_2"/><child link="leg2_cross_e2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.7071067811865476 0 0.7071067811865475"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 13: inner axis a2 = unit(a1 x l) of the elbow U; the distal link frame origin is U_e -->
  <joint name="leg2_inner_e2" type="revolute">
    <parent link="leg2_cross_e2"/><child link="leg2_distal_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.18484865636290132 -0.965226371625672 -0.18484865636290135"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 14: inner axis of the platform U at U_p, end of the distal link (L2 = 452 mm) -->
  <joint name="leg2_inner_p2" type="revolute">
    <parent link="leg2_distal_2"/><child link="leg2_cross_p2"/>
    <origin xyz="-0.24202950021649622 0.116 -0.3636890444115041" rpy="0 0 0"/>
    <axis xyz="-0.18484865636290132 -0.965226371625672 -0.18484865636290135"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 15: outer (compliant) axis a1 of the platform U -->
  <joint name="leg2_outer_p2" type="revolute">
    <parent link="leg2_cross_p2"/><child link="leg2_platform_side_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.7071067811865476 0 0.7071067811865475"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- frame 16: fixed on the platform (the paper's re-aligned frame; identity here) -->
  <joint name="leg2_platform_mount_2_fix" type="fixed">
    <parent link="leg2_platform_side_2"/><child link="leg2_platform_mount_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- frame 21: cut 2b, platform centre via link 2, (-s p, +a, 0); geometric error here -->
  <joint name="leg2_platform_offset_2" type="fixed">
    <parent link="leg2_platform_mount_2"/><child link="leg2_distal_cut_b"/>
    <origin xyz="-0.05 0.05 0" rpy="0 0 0"/>
  </joint>
</robot>
