"""
Writing a new mechanism in YAML
===============================

A mechanism is a YAML graph of links and joints. Here, an eccentric cam driving an offset
roller follower: its cam contact has two freedoms (it slides and rolls), and the centre of
the cam relative to the follower lies on the common normal. icrgraph counts the mobility,
finds every centre and draws them.
"""

import icrgraph
from icrgraph import plots as plotting

text = """
name: my-cam
units: cm
ground: "1"
links: {"1": {label: frame}, "2": {label: cam}, "3": {label: follower}}
joints:
  O: {type: R, links: ["1", "2"], at: [0, 0], actuated: true}
  C: {type: point, links: ["2"], at: [0.6, 0.8]}
  K: {type: cam, links: ["2", "3"], at: [0.6, 3.8], radius: 0.5,
      profile: {centre: C, radius: 2.5}}
  F: {type: P, links: ["1", "3"], at: [0.6, 3.8], axis: [0, 1]}
"""
cam = icrgraph.Mechanism.from_yaml(text)
print("mobility:", icrgraph.topology(cam).mobility_free)   # 4 - 3 (3 - 3 + 1) = 1

# %%
# Every centre, and how it was found. ICR(2,3) is the meet of the common normal (through
# the roller's centre K and the disc's centre C) and the line through O normal to the guide:
# the follower's speed is the cam's angular speed times its distance from O.
centres = icrgraph.instant_centres(cam, actuators="free")
def six(v):
    return f"{round(v, 9) + 0.0:.6g}"   # to the centres' accuracy, without -0


for row in centres.rows():
    where = (f"({six(row['x'])}, {six(row['y'])})" if not row["at_infinity"]
             else f"at infinity, direction ({', '.join(map(six, row['direction']))})")
    print(f"ICR({','.join(row['pair'])}) {where:28s} by {row['method']}")

# %%
# A mistake in a file is reported with its line, column and a fix, every one at once.
try:
    icrgraph.Mechanism.from_yaml(text.replace("radius: 2.5", "radius: 2.4"))
except icrgraph.MechanismFileError as error:
    print(error)

# %%
ax = plotting.plot_mechanism(cam, centres=True, kennedy_lines=True)
