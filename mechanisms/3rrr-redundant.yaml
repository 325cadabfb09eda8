# A kinematically redundant 3-RRR planar parallel robot: the bundled 3-RRR with its first leg
# made RRRR, an extra link between the crank and the distal link, driven at its elbow. Four
# actuators for the platform's three freedoms: with the platform held, the first leg still
# folds (a self-motion of one freedom), which can move it away from singularities. After the
# kinematically redundant legs of Gosselin, Laliberté & Veillette, IEEE T-RO 31(2), 2015;
# dimensions chosen for icrgraph.
name: 3rrr-redundant
title: Kinematically redundant 3-RRR planar parallel robot (one RRRR leg)
source: redundant legs after Gosselin, Laliberté & Veillette (2015); dimensions chosen for icrgraph
ground: 1
platform: 8
links:
  1: {label: base}
  2: {label: crank}
  3: {label: crank}
  4: {label: crank}
  5: {label: distal}
  6: {label: distal}
  7: {label: distal}
  8: {label: platform}
  9: {label: middle link}
joints:
  A1: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  A2: {type: R, links: [1, 3], at: [10, 0], actuated: true}
  A3: {type: R, links: [1, 4], at: [5, 8.660254037844386], actuated: true}
  B1: {type: R, links: [2, 9], at: [1.2, 2.8], actuated: true}
  D1: {type: R, links: [9, 5], at: [2.6, 3.4]}
  B2: {type: R, links: [3, 6], at: [9.5, 2.9]}
  B3: {type: R, links: [4, 7], at: [7.6, 6.9]}
  C1: {type: R, links: [5, 8], at: [3.084888892202555, 1.8930134149885616]}
  C2: {type: R, links: [6, 8], at: [7.349231551964771, 2.644896981858467]}
  C3: {type: R, links: [7, 8], at: [4.565879555832674, 5.962019382530521]}
