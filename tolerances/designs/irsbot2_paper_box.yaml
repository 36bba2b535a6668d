# IRSbot-2 over the box of the paper's Fig. 5 (irsbot2.md): x from -400 mm to 0 mm,
# z from -550 mm to -450 mm, well away from the flat parallelograms, with the
# geometric-error grade ten times finer (max 2e-3 rad, 20 um). A quick design to batch.
extends: ../irsbot2.yaml

joints:
  "leg?_inner_p?":
    geometric_error: {max: [2e-3 rad, 2e-3 rad, 2e-3 rad, 20 um, 20 um, 20 um]}
  "leg?_elbow_offset_?":
    geometric_error: {max: [2e-3 rad, 2e-3 rad, 2e-3 rad, 20 um, 20 um, 20 um]}
  "leg?_platform_offset_?":
    geometric_error: {max: [2e-3 rad, 2e-3 rad, 2e-3 rad, 20 um, 20 um, 20 um]}

workspace:
  prescribe:
    x: {from: -400 mm, to: 0 mm, step: 50 mm}
    z: {from: -550 mm, to: -450 mm, step: 50 mm}
