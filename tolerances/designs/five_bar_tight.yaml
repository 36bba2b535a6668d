# The five-bar of ../five_bar.yaml with its passive pins on tighter bushings: 5 um of
# radial and axial play instead of 20 um, the tilt 2.5e-4 rad instead of 1e-3 rad.
extends: ../five_bar.yaml

joints:
  pass1:
    clearance: {radial_rotation: 2.5e-4 rad, radial_translation: 5 um, axial_translation: 5 um}
  pass2:
    clearance: {radial_rotation: 2.5e-4 rad, radial_translation: 5 um, axial_translation: 5 um}
