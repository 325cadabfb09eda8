# A kinematically redundant planar parallel robot whose legs are slotted levers: each lever
# turns about a driven base pivot, and a pin of the platform runs in its slot (a pin-in-slot
# joint, two freedoms: the passive prismatic and revolute joints of a 3-RPR leg in one). The
# first lever's pivot rides on a driven carriage along the base: one freedom more than the
# platform needs, the degree of kinematic redundancy, as in Baron et al.'s robot.
name: slotted-3rpr
title: Kinematically redundant 3-RPR with slotted levers (PRPR + 2 RPR, pin-in-slot legs)
description: >-
  Levers 3, 4 and 5 turn about driven pivots A1, A2, A3 (A1 on carriage 2, which slides along
  the base, driven at D). Each lever's slot runs from its pivot through a pin of the platform
  (S1, S2, S3). With the levers and the carriage locked, each pin may only move along its
  slot, so ICR(base, platform) of the robot without one lever is the meet of the other two
  slots' normals through their pins; the three coincide where the three normals meet in one
  point, a forward-kinematic singularity.
source: dimensions chosen for icrgraph (base of the bundled 3-RRR and 3-RPR)
units: cm
ground: 1
platform: 6
redundant: [D]
links:
  1: {label: base}
  2: {label: carriage}
  3: {label: lever}
  4: {label: lever}
  5: {label: lever}
  6: {label: platform}
joints:
  D: {type: P, links: [1, 2], at: [0, 0], axis: [1, 0], actuated: true, range: [-3, 3]}
  A1: {type: R, links: [2, 3], at: [0, 0], actuated: true}
  A2: {type: R, links: [1, 4], at: [10, 0], actuated: true}
  A3: {type: R, links: [1, 5], at: [5, 8.660254037844386], actuated: true}
  S1: {type: slot, links: [3, 6], at: [4, 3], axis: [4, 3]}
  S2: {type: slot, links: [4, 6], at: [6.5, 3.2], axis: [-3.5, 3.2]}
  S3: {type: slot, links: [5, 6], at: [5.2, 5.5], axis: [0.2, -3.160254037844386]}
