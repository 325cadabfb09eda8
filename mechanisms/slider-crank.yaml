# An in-line slider-crank: crank 2, connecting rod 6, crank at 60 degrees, slide along the
# x axis through the crank pivot. Dimensions chosen for icrgraph (the textbook in-line
# slider-crank, cf. Norton, Design of Machinery, ch. 4 and 6).
name: slider-crank
title: In-line slider-crank
source: dimensions chosen for icrgraph (crank 2, rod 6, crank angle 60 degrees)
ground: 1
platform: 4
links:
  1: {label: frame}
  2: {label: crank}
  3: {label: connecting rod}
  4: {label: slider}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0], actuated: true}
  A: {type: R, links: [2, 3], at: [1, 1.7320508075688772]}
  B: {type: R, links: [3, 4], at: [6.744562646538029, 0]}
  S: {type: P, links: [1, 4], at: [6.744562646538029, 0], axis: [1, 0]}
