# A Stephenson six-bar: the two ternary links 1 (frame) and 4 are joined by three paths of
# binary links (one, one and two links long), so they share no joint.
# Joint positions chosen for icrgraph as a generic configuration.
name: stephenson-sixbar
title: Stephenson six-bar linkage
source: topology after Hartenberg & Denavit, Kinematic Synthesis of Linkages (1964), ch. 3; positions chosen for icrgraph
ground: 1
platform: 6
links:
  1: {label: frame (ternary)}
  2: {label: crank}
  3: {label: rocker}
  4: {label: ternary coupler}
  5: {label: rocker}
  6: {label: output coupler}
joints:
  A0: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  B0: {type: R, links: [1, 3], at: [5, 0]}
  C0: {type: R, links: [1, 5], at: [9, 1]}
  A: {type: R, links: [2, 4], at: [0.8, 2.5]}
  B: {type: R, links: [3, 4], at: [5.6, 3.2]}
  C: {type: R, links: [4, 6], at: [3.4, 5.1]}
  D: {type: R, links: [6, 5], at: [8.2, 5.6]}
