# A platform path of the paper's robot that turns the platform both ways (docs/planning.md,
# the comparison of the planners): 60 degrees one way, 45 the other, and back to the start.
waypoints:
  - [8, 6, 0]
  - [7, 5.5, 60]
  - [8.5, 6.5, -45]
  - [8, 6, 0]
interpolation: linear
samples: 200
