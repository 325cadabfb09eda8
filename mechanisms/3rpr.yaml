# A 3-RPR planar parallel robot: three legs with actuated lengths between an equilateral
# base (side 10) and an equilateral platform (circumradius 2.5), the platform centred at
# (5, 3.5) and turned by 10 degrees. The classic architecture of Gosselin & Angeles (1990)
# and Merlet, Parallel Robots (2006); dimensions chosen for icrgraph.
name: 3rpr
title: 3-RPR planar parallel robot
source: architecture of Gosselin & Angeles (1990); dimensions chosen for icrgraph
ground: 1
platform: 5
links:
  1: {label: base}
  2: {label: leg, actuated: length, range: [1, 12]}
  3: {label: leg, actuated: length, range: [1, 12]}
  4: {label: leg, actuated: length, range: [1, 12]}
  5: {label: platform}
joints:
  A1: {type: R, links: [1, 2], at: [0, 0]}
  A2: {type: R, links: [1, 3], at: [10, 0]}
  A3: {type: R, links: [1, 4], at: [5, 8.660254037844386]}
  B1: {type: R, links: [2, 5], at: [3.084888892202555, 1.8930134149885616]}
  B2: {type: R, links: [3, 5], at: [7.349231551964771, 2.644896981858467]}
  B3: {type: R, links: [4, 5], at: [4.565879555832674, 5.962019382530521]}
