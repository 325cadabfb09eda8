# A geared five-bar: two gears on the frame (pitch radii 1.6 and 2.4, centres 4 apart)
# mesh at their pitch point G, and each carries a crank pin (A, B) of a two-link coupler
# (4, 5) joined at D. The mesh ties the two cranks, so one drive moves it all.
# Dimensions chosen for icrgraph.
name: geared-fivebar
title: Geared five-bar linkage
source: the classic geared five-bar; dimensions chosen for icrgraph
ground: 1
links:
  1: {label: frame}
  2: {label: gear 2 (crank)}
  3: {label: gear 3 (crank)}
  4: {label: coupler}
  5: {label: coupler}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  O3: {type: R, links: [1, 3], at: [4, 0]}
  G: {type: gear, links: [2, 3], at: [1.6, 0], centres: [O2, O3], radii: [1.6, 2.4]}
  A: {type: R, links: [2, 4], at: [0.5130302149885032, 1.4095389311788624]}
  B: {type: R, links: [3, 5], at: [3.486969785011497, 1.4095389311788624]}
  D: {type: R, links: [4, 5], at: [2.0, 4.015094698853556]}
