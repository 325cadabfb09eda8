# A crank and slotted lever quick-return (Whitworth type): crank 2 turns about O2, its pin A
# runs in the slot of lever 3 (pivoted at O3), and rod 4 drives the ram 5 along the ground.
# Dimensions chosen for icrgraph: crank 1.5, pivots 3 apart, lever 6, rod 2, crank at 60 deg.
name: quick-return
title: Crank and slotted lever quick-return
source: the classic quick-return of shaping machines; dimensions chosen for icrgraph
ground: 1
platform: 5
links:
  1: {label: frame}
  2: {label: crank}
  3: {label: slotted lever}
  4: {label: rod}
  5: {label: ram}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  O3: {type: R, links: [1, 3], at: [0, -3]}
  A: {type: slot, links: [3, 2], at: [0.7500000000000002, 1.299038105676658], axis: [0.7500000000000002, 4.299038105676658]}
  B: {type: R, links: [3, 4], at: [1.0311713080003213, 2.9107263287650955]}
  C: {type: R, links: [4, 5], at: [2.9423899088906897, 3.5]}
  S: {type: P, links: [1, 5], at: [2.9423899088906897, 3.5], axis: [1, 0]}
