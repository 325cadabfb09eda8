# A kinematically redundant 3-PRRR planar parallel robot: each leg has an actuated slider on
# a side of the equilateral base (side 10), an actuated revolute on the slider, and two
# passive revolutes; six actuators for the three freedoms of the platform (redundancy 3).
# Architecture of Ebrahimi, Carretero & Boudreau, "3-PRRR redundant planar parallel
# manipulator: inverse displacement, workspace and singularity analyses", Mech. Mach.
# Theory 42 (2007); dimensions chosen for icrgraph. A slider's value is the coordinate of its
# point along the rail's axis, measured from the origin: each range spans its side of the base.
name: 3prrr
title: Kinematically redundant 3-PRRR planar parallel robot
source: architecture of Ebrahimi, Carretero & Boudreau (2007); dimensions chosen for icrgraph
ground: 1
platform: 11
links:
  1: {label: base}
  2: {label: slider}
  3: {label: slider}
  4: {label: slider}
  5: {label: proximal}
  6: {label: proximal}
  7: {label: proximal}
  8: {label: distal}
  9: {label: distal}
  10: {label: distal}
  11: {label: platform}
joints:
  S1: {type: P, links: [1, 2], at: [4, 0], axis: [1, 0], actuated: true, range: [0, 10]}
  S2: {type: P, links: [1, 3], at: [8, 3.4641016151377544], axis: [-0.5, 0.8660254037844386], actuated: true, range: [-5, 5]}
  S3: {type: P, links: [1, 4], at: [3, 5.196152422706632], axis: [-0.5, -0.8660254037844386], actuated: true, range: [-10, 0]}
  R1: {type: R, links: [2, 5], at: [4, 0], actuated: true}
  R2: {type: R, links: [3, 6], at: [8, 3.4641016151377544], actuated: true}
  R3: {type: R, links: [4, 7], at: [3, 5.196152422706632], actuated: true}
  E1: {type: R, links: [5, 8], at: [2.2, 0.9]}
  E2: {type: R, links: [6, 9], at: [8.9, 2.2]}
  E3: {type: R, links: [7, 10], at: [3.4, 6.9]}
  C1: {type: R, links: [8, 11], at: [3.084888892202555, 1.8930134149885616]}
  C2: {type: R, links: [9, 11], at: [7.349231551964771, 2.644896981858467]}
  C3: {type: R, links: [10, 11], at: [4.565879555832674, 5.962019382530521]}
