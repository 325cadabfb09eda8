# A 4-RPR planar parallel robot: four legs with actuated lengths between a rectangular base
# (10 by 8) and a quadrilateral platform. Four actuators for the platform's three freedoms:
# actuation-redundant (one more actuator than freedoms), with no kinematic redundancy (the
# platform held, nothing moves). Its six mobility-1 sub-mechanisms keep two legs each; at a
# forward singularity all four leg lines meet in one point. Architecture of the
# actuation-redundant planar parallel robots of Merlet, Parallel Robots (2006), ch. 3;
# dimensions chosen for icrgraph.
name: 4rpr
title: Actuation-redundant 4-RPR planar parallel robot
source: architecture after Merlet, Parallel Robots (2006); dimensions chosen for icrgraph
ground: 1
platform: 6
links:
  1: {label: base}
  2: {label: leg, actuated: length, range: [1, 12]}
  3: {label: leg, actuated: length, range: [1, 12]}
  4: {label: leg, actuated: length, range: [1, 12]}
  5: {label: leg, actuated: length, range: [1, 12]}
  6: {label: platform}
joints:
  A1: {type: R, links: [1, 2], at: [0, 0]}
  A2: {type: R, links: [1, 3], at: [10, 0]}
  A3: {type: R, links: [1, 4], at: [10, 8]}
  A4: {type: R, links: [1, 5], at: [0, 8]}
  B1: {type: R, links: [2, 6], at: [3.9, 3.1]}
  B2: {type: R, links: [3, 6], at: [6.6, 2.8]}
  B3: {type: R, links: [4, 6], at: [6.3, 5.3]}
  B4: {type: R, links: [5, 6], at: [3.7, 4.8]}
