# IRSbot-2 with flexure pivots ten times stiffer in the outer U joints (a thicker blade,
# same axis): every stiffness of ../irsbot2.yaml times 10. The list replaces the base's.
extends: ../irsbot2.yaml

joints:
  "leg?_outer_*":
    stiffness: [1e9 N*m/rad, 1e9 N*m/rad, 10 N*m/rad, 3.51e9 N/m, 3.51e9 N/m, 4.39e9 N/m]
