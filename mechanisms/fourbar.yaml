# A Grashof crank-rocker four-bar: ground 4, crank 2, coupler 4, rocker 3 (length units),
# crank at 60 degrees. Dimensions chosen for icrgraph as a textbook-style example
# (cf. the four-bar examples of Norton, Design of Machinery, ch. 6).
name: fourbar
title: Crank-rocker four-bar linkage
source: dimensions chosen for icrgraph (textbook-style crank-rocker)
ground: 1
platform: 3
links:
  1: {label: ground}
  2: {label: crank}
  3: {label: coupler}
  4: {label: rocker}
joints:
  O2: {type: R, links: [1, 2], at: [0, 0], actuated: true, range: [-180, 180]}
  A: {type: R, links: [2, 3], at: [1, 1.7320508075688772]}
  B: {type: R, links: [3, 4], at: [4.830950434138012, 2.882624043472518]}
  O4: {type: R, links: [4, 1], at: [4, 0]}
