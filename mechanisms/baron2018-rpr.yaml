# The kinematically redundant planar parallel robot with RPR legs of
# N. Baron, A. Philippides and N. Rojas, "A Geometric Method of Singularity Avoidance for
# Kinematically Redundant Planar Parallel Robots", ARK 2018, Fig. 1 and section 4.
# Joint coordinates are those of the paper's numerical example (section 4).
name: baron2018-rpr
title: Kinematically redundant planar parallel robot with RPR legs (Baron, Philippides & Rojas, ARK 2018)
source: Baron, Philippides & Rojas, ARK 2018, Fig. 1 (topology) and section 4 (joint coordinates)
ground: 1          # the fixed link
platform: 7        # the end-effector link
links:
  1: {label: base}
  2: {label: moving base}
  3: {label: leg, actuated: length}     # an RPR leg: a binary link whose length is actuated
  4: {label: leg, actuated: length}
  5: {label: leg, actuated: length}
  6: {label: leg, actuated: length}
  7: {label: platform}
joints:
  P1: {type: R, links: [1, 3], at: [0, 2]}
  P2: {type: R, links: [1, 4], at: [16, 2]}
  P3: {type: R, links: [1, 2], at: [9, 1]}
  P4: {type: R, links: [2, 5], at: [3.05, 5.36]}
  P5: {type: R, links: [2, 6], at: [14.47, 1.70]}
  P6: {type: R, links: [3, 5, 7], at: [6, 6]}      # a multiple joint: three links share one pin
  P7: {type: R, links: [4, 6, 7], at: [10, 6]}
