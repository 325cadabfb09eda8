# The double-butterfly eight-bar: two "butterflies" (pairs of ternary links pinned together,
# 1-2 at X and 3-4 at Y) joined by four binary links. Kennedy's theorem alone cannot locate
# all 28 centres of this indeterminate linkage (cf. D. E. Foster and G. R. Pennock,
# "Graphical methods to locate the secondary instant centers of single-degree-of-freedom
# indeterminate linkages", J. Mech. Des. 125, 2003). Positions chosen for icrgraph.
name: double-butterfly
title: Double-butterfly eight-bar linkage
source: topology after Foster & Pennock (2003); positions chosen for icrgraph
ground: 1
platform: 3
links:
  1: {label: frame (ternary)}
  2: {label: ternary}
  3: {label: ternary}
  4: {label: ternary}
  5: {label: binary}
  6: {label: binary}
  7: {label: binary}
  8: {label: binary}
joints:
  X: {type: R, links: [1, 2], at: [0, 0]}
  Y: {type: R, links: [3, 4], at: [0.5, 5]}
  A1: {type: R, links: [1, 5], at: [-3, 1]}
  A2: {type: R, links: [1, 6], at: [-2, -2.5], actuated: true}
  B1: {type: R, links: [2, 7], at: [3, 1.5]}
  B2: {type: R, links: [2, 8], at: [2.5, -2]}
  C1: {type: R, links: [5, 3], at: [-2.5, 5.5]}
  C2: {type: R, links: [7, 3], at: [3.2, 6.2]}
  D1: {type: R, links: [6, 4], at: [-1.8, 3.2]}
  D2: {type: R, links: [8, 4], at: [2.2, 3.0]}
