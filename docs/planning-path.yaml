# A platform path of the paper's robot (docs/planning.md): with its redundancy held fixed
# the robot runs through two singularities on the way; icrgraph plan finds one that does not.
waypoints:
  - [8, 6, 0]
  - [4.6, 4.6, 0]
  - [8.6, 8.6, 35]
interpolation: linear
samples: 200
