# IRSbot-2 tolerance file: the case study of Corradi, Caro, Chablat, Cardou (ICRA 2014, Sec. IV).
# Geometry, frame numbers and the assumptions [A1..A7] are in the comment block at the top of
# ../robots/irsbot2.urdf (source: docs/irsbot2_geometry.md). Error sources sit where the paper puts them:
#   geometric errors on frames 5, 8, 11, 14, 19, 21 (elbow offsets, the platform U inner
#     joints that end the distal links, the platform offsets), sampled between the paper's bounds;
#   clearances on the inner U joints 7, 8, 13, 14 (bearings);
#   elasticity on the compliant outer U joints 6, 9, 12, 15 (flexure pivots, no free motion);
#   beams (VJM) on the two distal links of each leg (L2 = 452 mm, from the URDF).
# The proximal parallelograms (frames 1-4) are perfect.
# [A] the workspace box is irsbot2.md Sec. 4's "bigger usable region"; the paper's own runs use
# its x <= 0 half (x from -400 mm to 0 mm). Home pose H = (0, 0, -500 mm) lies between grid rows
# z = -515 mm and z = -490 mm; the sweep starts at the grid pose nearest to it.
# Caution: above z = -315 mm this box crosses the flat configuration of the parallelograms
# (crank parallel to the fixed side w; |sin(crank, w)| drops to 0.001 at (+-25, -190) and
# (-+150, -265) mm, never exactly 0 on the grid). The sweep stays in the parallelogram branch
# (checked, robots/EXPECTED.md), but for a physically sound box stop at z = -340 mm
# (|sin| >= 0.23) or use irsbot2.md's z from -550 mm to -450 mm (|sin| >= 0.54).
robot: ../../robots/irsbot2.urdf
base: base_link
platform: platform

closures:
  - {a: leg1_par_cut_a, b: leg1_par_cut_b, type: weld}          # leg 1 parallelogram, cut at joint 4
  - {a: leg1_distal_cut_a, b: leg1_distal_cut_b, type: weld}    # leg 1 distal loop, frames 20 ~ 21
  - {a: leg2_par_cut_a, b: leg2_par_cut_b, type: weld}          # leg 2 parallelogram
  - {a: leg2_distal_cut_a, b: leg2_distal_cut_b, type: weld}    # leg 2 distal loop
  - {a: leg2_platform, b: platform, type: weld}                 # leg 2 end effector 19' on the platform
actuated: [leg1_q1, leg2_q1]

joints:
  "leg?_inner_e?":                # frames 7, 13: inner axis of the elbow U
    clearance: {radial_rotation: 7.55e-4 rad, axial_rotation: 10 rad,
                radial_translation: 29 um, axial_translation: 29 um}
  "leg?_inner_p?":                # frames 8, 14: inner axis of the platform U, end of the link
    clearance: {radial_rotation: 7.55e-4 rad, axial_rotation: 10 rad,
                radial_translation: 29 um, axial_translation: 29 um}
    geometric_error:
      min: [1e-4 rad, 1e-4 rad, 1e-4 rad, 1 um, 1 um, 1 um]
      max: [2e-2 rad, 2e-2 rad, 2e-2 rad, 0.2 mm, 0.2 mm, 0.2 mm]
  "leg?_outer_*":                 # frames 6, 9, 12, 15: outer axes of both U joints
    compliant: true
    stiffness: [1e8 N*m/rad, 1e8 N*m/rad, 1 N*m/rad, 3.51e8 N/m, 3.51e8 N/m, 4.39e8 N/m]
  "leg?_elbow_offset_?":          # frames 5, 11
    geometric_error:
      min: [1e-4 rad, 1e-4 rad, 1e-4 rad, 1 um, 1 um, 1 um]
      max: [2e-2 rad, 2e-2 rad, 2e-2 rad, 0.2 mm, 0.2 mm, 0.2 mm]
  "leg?_platform_offset_?":       # frames 19, 21
    geometric_error:
      min: [1e-4 rad, 1e-4 rad, 1e-4 rad, 1 um, 1 um, 1 um]
      max: [2e-2 rad, 2e-2 rad, 2e-2 rad, 0.2 mm, 0.2 mm, 0.2 mm]

links:
  "leg?_distal_?":                # from the elbow U centre to the platform U centre
    beam: {radius: 40 mm, young: 60 GPa, poisson: 0.3}

geometric_errors: {seed: 2014}

workspace:
  prescribe:
    x: {from: -400 mm, to: 400 mm, step: 100 mm}
    z: {from: -590 mm, to: -190 mm, step: 100 mm}
  initial: {leg1_q1: -2.691492254028634 rad, leg2_q1: -0.4501003995611592 rad}   # home pose H

branch_and_bound: {orientation_gap: 1e-6 rad, position_gap: 1e-3 mm}

requirements: {max_position_error: 20 um, assemble: everywhere}
