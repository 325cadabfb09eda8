# A Watt six-bar (Watt II inversion: the ground is one of the two adjacent ternary links):
# two four-bar loops in series sharing the ternary rocker 2, pivoted on the frame at O.
# Joint positions chosen for icrgraph as a generic configuration.
name: watt-sixbar
title: Watt six-bar linkage (Watt II)
source: topology after Hartenberg & Denavit, Kinematic Synthesis of Linkages (1964), ch. 3; positions chosen for icrgraph
ground: 1
platform: 6
links:
  1: {label: frame (ternary)}
  2: {label: ternary rocker}
  3: {label: crank}
  4: {label: coupler}
  5: {label: rocker}
  6: {label: output coupler}
joints:
  O: {type: R, links: [1, 2], at: [0, 0]}
  A0: {type: R, links: [1, 3], at: [4, 0], actuated: true}
  A: {type: R, links: [3, 4], at: [4.6, 2.4]}
  C: {type: R, links: [4, 2], at: [1.5, 2.1]}
  B0: {type: R, links: [1, 5], at: [-4, 0.3]}
  B: {type: R, links: [5, 6], at: [-4.3, 3.1]}
  D: {type: R, links: [6, 2], at: [-1.4, 2.3]}
