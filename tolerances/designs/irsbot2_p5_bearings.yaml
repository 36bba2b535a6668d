# IRSbot-2 with P5-grade bearings in the inner U joints: radial and axial play 8 um
# instead of the case study's 29 um, the tilt they allow scaled alike (2.1e-4 rad for
# 7.55e-4 rad). Everything else is ../irsbot2.yaml.
extends: ../irsbot2.yaml

joints:
  "leg?_inner_e?":
    clearance: {radial_rotation: 2.1e-4 rad, radial_translation: 8 um, axial_translation: 8 um}
  "leg?_inner_p?":
    clearance: {radial_rotation: 2.1e-4 rad, radial_translation: 8 um, axial_translation: 8 um}
