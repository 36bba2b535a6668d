<?xml version="1.0"?>
<!--
  3-leg Delta robot (a paratol test robot), dimensions of a small commercial Delta. Units m, rad.
  Base radius 0.2 (actuated pivots at radius 0.2, azimuths 0, 120, 240 deg), platform radius 0.05,
  upper arms 0.3, parallelogram rods 0.7, rod spacing 0.06 (rods at +-0.03 along the arm axis).
  Base frame: z up, platform below. Home pose: platform centre at (0, 0, -0.65) with the
  three motors at q = 0.339466819374044 rad (19.4500 deg below horizontal), every other
  joint at 0; every frame after the upper arms is parallel to the base there.
  URDF cannot hold ball joints or loops: each ball at an elbow is 3 intersecting revolutes
  (arm axis t, l x t, and the rod axis l = the rod spin); the platform hangs off rod 1a through
  a 3-revolute ball (l, l x t, t); the far ends of the 5 other rods (stubs `legI_rod_K_tip`)
  close on the platform stubs `platform_ball_IK` with `point` closures (tolerances/delta3.yaml).
  Expected: 24 moving joints, 15 closure rows, dof 9 = 3 translations + 6 idle rod spins.
-->
<robot name="delta3">
  <link name="base_link"/>
  <link name="platform"/>
  <link name="leg1_upper_arm"/>
  <link name="leg1_ball_a_1"/>
  <link name="leg1_ball_a_2"/>
  <link name="leg1_rod_a"/>
  <link name="leg1_wrist_a_1"/>
  <link name="leg1_wrist_a_2"/>
  <link name="leg1_wrist_a_3"/>
  <link name="leg1_ball_b_1"/>
  <link name="leg1_ball_b_2"/>
  <link name="leg1_rod_b"/>
  <link name="leg1_rod_b_tip"/>
  <link name="platform_ball_1b"/>
  <link name="leg2_upper_arm"/>
  <link name="leg2_ball_a_1"/>
  <link name="leg2_ball_a_2"/>
  <link name="leg2_rod_a"/>
  <link name="leg2_rod_a_tip"/>
  <link name="leg2_ball_b_1"/>
  <link name="leg2_ball_b_2"/>
  <link name="leg2_rod_b"/>
  <link name="leg2_rod_b_tip"/>
  <link name="platform_ball_2a"/>
  <link name="platform_ball_2b"/>
  <link name="leg3_upper_arm"/>
  <link name="leg3_ball_a_1"/>
  <link name="leg3_ball_a_2"/>
  <link name="leg3_rod_a"/>
  <link name="leg3_rod_a_tip"/>
  <link name="leg3_ball_b_1"/>
  <link name="leg3_ball_b_2"/>
  <link name="leg3_rod_b"/>
  <link name="leg3_rod_b_tip"/>
  <link name="platform_ball_3a"/>
  <link name="platform_ball_3b"/>

  <!-- ===== leg 1: base pivot at 0.2 m, azimuth 0 deg ===== -->
  <!-- actuated: upper-arm angle below the horizontal (rotation about the tangent, +q = down); the arm frame x runs along the arm -->
  <joint name="leg1_motor" type="revolute">
    <parent link="base_link"/><child link="leg1_upper_arm"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-1.5" upper="1.5" effort="0" velocity="0"/>
  </joint>
  <!-- rod a: elbow ball = 3 revolutes through its centre, axes t (arm axis), l x t, l (the rod's spin) -->
  <joint name="leg1_elbow_a_1" type="revolute">
    <parent link="leg1_upper_arm"/><child link="leg1_ball_a_1"/>
    <origin xyz="0.3 0.03 0" rpy="0 -0.339466819374044 0"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg1_elbow_a_2" type="revolute">
    <parent link="leg1_ball_a_1"/><child link="leg1_ball_a_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.785863834468647 0 -0.6183995744453863"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg1_elbow_a_3" type="revolute">
    <parent link="leg1_ball_a_2"/><child link="leg1_rod_a"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.6183995744453863 0 -0.785863834468647"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- the platform hangs off rod 1a through a 3-revolute ball: axes l (spin), l x t, t -->
  <joint name="leg1_wrist_a_1" type="revolute">
    <parent link="leg1_rod_a"/><child link="leg1_wrist_a_1"/>
    <origin xyz="-0.43287970211177035 0 -0.5501046841280529" rpy="0 0 0"/>
    <axis xyz="-0.6183995744453863 0 -0.785863834468647"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg1_wrist_a_2" type="revolute">
    <parent link="leg1_wrist_a_1"/><child link="leg1_wrist_a_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.785863834468647 0 -0.6183995744453863"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg1_wrist_a_3" type="revolute">
    <parent link="leg1_wrist_a_2"/><child link="leg1_wrist_a_3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- platform frame at its centre, axes parallel to the base at home -->
  <joint name="platform_fix" type="fixed">
    <parent link="leg1_wrist_a_3"/><child link="platform"/>
    <origin xyz="-0.05 -0.03 0" rpy="0 0 0"/>
  </joint>
  <!-- rod b: elbow ball = 3 revolutes through its centre, axes t (arm axis), l x t, l (the rod's spin) -->
  <joint name="leg1_elbow_b_1" type="revolute">
    <parent link="leg1_upper_arm"/><child link="leg1_ball_b_1"/>
    <origin xyz="0.3 -0.03 0" rpy="0 -0.339466819374044 0"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg1_elbow_b_2" type="revolute">
    <parent link="leg1_ball_b_1"/><child link="leg1_ball_b_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.785863834468647 0 -0.6183995744453863"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg1_elbow_b_3" type="revolute">
    <parent link="leg1_ball_b_2"/><child link="leg1_rod_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.6183995744453863 0 -0.785863834468647"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- far end of rod b (ball centre), closes on the platform -->
  <joint name="leg1_rod_b_tip_fix" type="fixed">
    <parent link="leg1_rod_b"/><child link="leg1_rod_b_tip"/>
    <origin xyz="-0.43287970211177035 0 -0.5501046841280529" rpy="0 0 0"/>
  </joint>
  <!-- platform-side centre of the ball of leg 1 rod b -->
  <joint name="platform_ball_1b_fix" type="fixed">
    <parent link="platform"/><child link="platform_ball_1b"/>
    <origin xyz="0.05 -0.03 0" rpy="0 0 0"/>
  </joint>

  <!-- ===== leg 2: base pivot at 0.2 m, azimuth 120 deg ===== -->
  <!-- actuated: upper-arm angle below the horizontal (rotation about the tangent, +q = down); the arm frame x runs along the arm -->
  <joint name="leg2_motor" type="revolute">
    <parent link="base_link"/><child link="leg2_upper_arm"/>
    <origin xyz="-0.09999999999999996 0.17320508075688776 0" rpy="0 0 2.0943951023931953"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-1.5" upper="1.5" effort="0" velocity="0"/>
  </joint>
  <!-- rod a: elbow ball = 3 revolutes through its centre, axes t (arm axis), l x t, l (the rod's spin) -->
  <joint name="leg2_elbow_a_1" type="revolute">
    <parent link="leg2_upper_arm"/><child link="leg2_ball_a_1"/>
    <origin xyz="0.2999999999999999 0.030000000000000037 0" rpy="0.2967928614376078 0.16727113339247618 -2.069331677660128"/>
    <axis xyz="-0.8660254037844388 -0.49999999999999983 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg2_elbow_a_2" type="revolute">
    <parent link="leg2_ball_a_1"/><child link="leg2_ball_a_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.3929319172343234 0.6805780445652975 -0.6183995744453863"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg2_elbow_a_3" type="revolute">
    <parent link="leg2_ball_a_2"/><child link="leg2_rod_a"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.30919978722269303 -0.5355497411591907 -0.7858638344686472"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- far end of rod a (ball centre), closes on the platform -->
  <joint name="leg2_rod_a_tip_fix" type="fixed">
    <parent link="leg2_rod_a"/><child link="leg2_rod_a_tip"/>
    <origin xyz="0.2164398510558851 -0.3748848188114334 -0.5501046841280529" rpy="0 0 0"/>
  </joint>
  <!-- rod b: elbow ball = 3 revolutes through its centre, axes t (arm axis), l x t, l (the rod's spin) -->
  <joint name="leg2_elbow_b_1" type="revolute">
    <parent link="leg2_upper_arm"/><child link="leg2_ball_b_1"/>
    <origin xyz="0.2999999999999999 -0.02999999999999998 0" rpy="0.2967928614376078 0.16727113339247618 -2.069331677660128"/>
    <axis xyz="-0.8660254037844388 -0.49999999999999983 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg2_elbow_b_2" type="revolute">
    <parent link="leg2_ball_b_1"/><child link="leg2_ball_b_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.3929319172343234 0.6805780445652975 -0.6183995744453863"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg2_elbow_b_3" type="revolute">
    <parent link="leg2_ball_b_2"/><child link="leg2_rod_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.30919978722269303 -0.5355497411591907 -0.7858638344686472"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- far end of rod b (ball centre), closes on the platform -->
  <joint name="leg2_rod_b_tip_fix" type="fixed">
    <parent link="leg2_rod_b"/><child link="leg2_rod_b_tip"/>
    <origin xyz="0.21643985105588506 -0.37488481881143343 -0.5501046841280529" rpy="0 0 0"/>
  </joint>
  <!-- platform-side centre of the ball of leg 2 rod a -->
  <joint name="platform_ball_2a_fix" type="fixed">
    <parent link="platform"/><child link="platform_ball_2a"/>
    <origin xyz="-0.050980762113533154 0.028301270189221947 0" rpy="0 0 0"/>
  </joint>
  <!-- platform-side centre of the ball of leg 2 rod b -->
  <joint name="platform_ball_2b_fix" type="fixed">
    <parent link="platform"/><child link="platform_ball_2b"/>
    <origin xyz="0.0009807621135331686 0.05830127018922193 0" rpy="0 0 0"/>
  </joint>

  <!-- ===== leg 3: base pivot at 0.2 m, azimuth 240 deg ===== -->
  <!-- actuated: upper-arm angle below the horizontal (rotation about the tangent, +q = down); the arm frame x runs along the arm -->
  <joint name="leg3_motor" type="revolute">
    <parent link="base_link"/><child link="leg3_upper_arm"/>
    <origin xyz="-0.10000000000000009 -0.17320508075688767 0" rpy="0 0 -2.094395102393196"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-1.5" upper="1.5" effort="0" velocity="0"/>
  </joint>
  <!-- rod a: elbow ball = 3 revolutes through its centre, axes t (arm axis), l x t, l (the rod's spin) -->
  <joint name="leg3_elbow_a_1" type="revolute">
    <parent link="leg3_upper_arm"/><child link="leg3_ball_a_1"/>
    <origin xyz="0.3 0.02999999999999999 0" rpy="-0.2967928614376077 0.1672711333924764 2.0693316776601285"/>
    <axis xyz="0.8660254037844384 -0.5000000000000004 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg3_elbow_a_2" type="revolute">
    <parent link="leg3_ball_a_1"/><child link="leg3_ball_a_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.39293191723432386 -0.6805780445652971 -0.6183995744453863"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg3_elbow_a_3" type="revolute">
    <parent link="leg3_ball_a_2"/><child link="leg3_rod_a"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.3091997872226935 0.5355497411591906 -0.7858638344686472"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- far end of rod a (ball centre), closes on the platform -->
  <joint name="leg3_rod_a_tip_fix" type="fixed">
    <parent link="leg3_rod_a"/><child link="leg3_rod_a_tip"/>
    <origin xyz="0.21643985105588537 0.3748848188114333 -0.5501046841280529" rpy="0 0 0"/>
  </joint>
  <!-- rod b: elbow ball = 3 revolutes through its centre, axes t (arm axis), l x t, l (the rod's spin) -->
  <joint name="leg3_elbow_b_1" type="revolute">
    <parent link="leg3_upper_arm"/><child link="leg3_ball_b_1"/>
    <origin xyz="0.3 -0.03000000000000001 0" rpy="-0.2967928614376077 0.1672711333924764 2.0693316776601285"/>
    <axis xyz="0.8660254037844384 -0.5000000000000004 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg3_elbow_b_2" type="revolute">
    <parent link="leg3_ball_b_1"/><child link="leg3_ball_b_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-0.39293191723432386 -0.6805780445652971 -0.6183995744453863"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="leg3_elbow_b_3" type="revolute">
    <parent link="leg3_ball_b_2"/><child link="leg3_rod_b"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.3091997872226935 0.5355497411591906 -0.7858638344686472"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <!-- far end of rod b (ball centre), closes on the platform -->
  <joint name="leg3_rod_b_tip_fix" type="fixed">
    <parent link="leg3_rod_b"/><child link="leg3_rod_b_tip"/>
    <origin xyz="0.2164398510558854 0.3748848188114333 -0.5501046841280529" rpy="0 0 0"/>
  </joint>
  <!-- platform-side centre of the ball of leg 3 rod a -->
  <joint name="platform_ball_3a_fix" type="fixed">
    <parent link="platform"/><child link="platform_ball_3a"/>
    <origin xyz="0.000980762113533127 -0.05830127018922193 0" rpy="0 0 0"/>
  </joint>
  <!-- platform-side centre of the ball of leg 3 rod b -->
  <joint name="platform_ball_3b_fix" type="fixed">
    <parent link="platform"/><child link="platform_ball_3b"/>
    <origin xyz="-0.05098076211353317 -0.028301270189221905 0" rpy="0 0 0"/>
  </joint>
</robot>
