# An inverted slider-crank (crank-shaper / oscillating-cylinder inversion): the block 3 is
# pinned to the crank 2 at A and slides along the rocking guide 4, pivoted on the frame at O4.
# Crank 2 at 45 degrees, pivots 4 apart. Dimensions chosen for icrgraph.
name: inverted-slider-crank
title: Inverted slider-crank
source: dimensions chosen for icrgraph (crank 2, pivot distance 4, crank angle 45 degrees)
ground: 1
platform: 3
links:
  1: {label: frame}
  2: {label: crank}
  3: {label: block}
  4: {label: guide}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  A: {type: R, links: [2, 3], at: [1.4142135623730951, 1.4142135623730951]}
  G: {type: P, links: [4, 3], at: [1.4142135623730951, 1.4142135623730951], axis: [-2.585786437626905, 1.4142135623730951]}
  O4: {type: R, links: [1, 4], at: [4, 0]}
