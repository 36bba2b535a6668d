# 3-leg Delta (../robots/delta3.urdf): the spatial test robot closed by point closures.
# Each rod's far-end ball is a `point` closure; the platform hangs off rod 1a through a
# 3-revolute ball. Expected (robots/EXPECTED.md): dof 9 = 3 platform translations + 6 idle rod
# spins, mobility 3, locked mobility 0, no redundant closure rows.
robot: ../robots/delta3.urdf
platform: platform

closures:                         # the far-end balls of the 5 rods that do not carry the platform
  - {a: leg1_rod_b_tip, b: platform_ball_1b, type: point}
  - {a: leg2_rod_a_tip, b: platform_ball_2a, type: point}
  - {a: leg2_rod_b_tip, b: platform_ball_2b, type: point}
  - {a: leg3_rod_a_tip, b: platform_ball_3a, type: point}
  - {a: leg3_rod_b_tip, b: platform_ball_3b, type: point}
actuated: [leg1_motor, leg2_motor, leg3_motor]

joints:
  "leg?_elbow_?_?":               # the 3 revolutes of each elbow ball
    clearance: {radial_rotation: 2e-3 rad, axial_rotation: 10 rad,
                radial_translation: 10 um, axial_translation: 10 um}
  "leg1_wrist_a_?":               # the ball that carries the platform
    clearance: {radial_rotation: 2e-3 rad, axial_rotation: 10 rad,
                radial_translation: 10 um, axial_translation: 10 um}
  "leg?_motor":                   # mounting errors of the motor shafts
    geometric_error:
      min: [-1e-4 rad, -1e-4 rad, -1e-4 rad, -20 um, -20 um, -20 um]
      max: [1e-4 rad, 1e-4 rad, 1e-4 rad, 20 um, 20 um, 20 um]

links:
  "leg?_rod_?":                   # carbon rods, 700 mm, from the elbow ball to the far ball
    beam: {radius: 4 mm, young: 100 GPa, poisson: 0.3}

geometric_errors: {seed: 3}

workspace:
  prescribe:
    x: {from: -50 mm, to: 50 mm, step: 50 mm}
    y: {from: -50 mm, to: 50 mm, step: 50 mm}
    z: {from: -700 mm, to: -600 mm, step: 50 mm}
  initial: {leg1_motor: 0.339466819374044 rad, leg2_motor: 0.339466819374044 rad, leg3_motor: 0.339466819374044 rad}   # home (0, 0, -650 mm)

branch_and_bound: {orientation_gap: 1e-6 rad, position_gap: 1 um}
