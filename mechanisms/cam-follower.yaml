name: cam-follower
title: Eccentric circular cam with an offset translating roller follower
description: >-
  A disc cam (link 2) turning about its pivot O: its profile is a circle of radius 2.5
  about C, 1 from the pivot. It drives a follower (link 3) sliding on a vertical guide 0.6
  to the right of the pivot, whose roller (radius 0.5, centre K) rides on the disc. The cam
  contact slides and rolls: two freedoms, one constraint (no motion along the common normal,
  the line through K and C), so Grübler gives M = 4 - 3 (3 - 3 + 1) = 1. ICR(2, 3) is where
  that normal meets the line through O normal to the guide; the follower's speed is the
  cam's angular speed times the distance of ICR(2, 3) from O.
source: the classical eccentric (circular) cam, e.g. Norton, Design of Machinery, ch. 8
units: cm
ground: "1"
platform: "3"
links:
  "1": {label: frame}
  "2": {label: cam}
  "3": {label: follower}
joints:
  O: {type: R, links: ["1", "2"], at: [0, 0], actuated: true}
  C: {type: point, links: ["2"], at: [0.6, 0.8], description: the centre of the cam's circle}
  K: {type: cam, links: ["2", "3"], at: [0.6, 3.8], radius: 0.5, profile: {centre: C, radius: 2.5}}
  F: {type: P, links: ["1", "3"], at: [0.6, 3.8], axis: [0, 1]}
