# Planar five-bar (../robots/five_bar.urdf): a small test robot that uses every error source
# once: clearances (pass1, pass2), a compliant joint with elasticity (pin), geometric errors
# as a measured value (distal_2_end_fix) and as sampled bounds (pass2), a beam (distal_1).
# Assembled at q = 0 with the tip at (0, 400 mm); 2 DOF, the tip frame is the platform.
robot: ../robots/five_bar.urdf
platform: tip

closures:
  - {a: tip, b: distal_2_end, type: weld}    # the distal pin, cut; planar: 3 rows redundant
actuated: [mot1, mot2]

joints:
  pass1:
    clearance: {radial_rotation: 1e-3 rad, axial_rotation: 10 rad,
                radial_translation: 20 um, axial_translation: 20 um}
  pass2:
    clearance: {radial_rotation: 1e-3 rad, axial_rotation: 10 rad,
                radial_translation: 20 um, axial_translation: 20 um}
    geometric_error:
      min: [-1e-4 rad, -1e-4 rad, -1e-4 rad, -10 um, -10 um, -10 um]
      max: [1e-4 rad, 1e-4 rad, 1e-4 rad, 10 um, 10 um, 10 um]
  pin:                            # a flexure pivot: no free motion, a soft axial rotation
    compliant: true
    stiffness: {radial_rotation: 1e5 N*m/rad, axial_rotation: 10 N*m/rad,
                radial_translation: 1e8 N/m, axial_translation: 1e8 N/m}
  distal_2_end_fix:               # a measured error of the cut end
    geometric_error:
      value: [0 rad, 0 rad, 2e-4 rad, 15 um, -5 um, 0 um]

links:
  distal_1:                       # from the elbow pin to the distal pin, 300 mm
    beam: {radius: 5 mm, young: 70 GPa, poisson: 0.33}

geometric_errors: {seed: 7}

workspace:
  prescribe:
    x: {from: -50 mm, to: 50 mm, step: 25 mm}
    y: {from: 350 mm, to: 450 mm, step: 25 mm}
  initial: {mot1: 0 rad, mot2: 0 rad}        # the URDF is assembled at q = 0 (elbows outward)

branch_and_bound: {orientation_gap: 1e-6 rad, position_gap: 1 um}

requirements: {max_position_error: 0.2 mm}
