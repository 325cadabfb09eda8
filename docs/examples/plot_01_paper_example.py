"""
The paper's worked example, end to end
======================================

Baron, Philippides & Rojas (ARK 2018), section 4: the kinematically redundant 3-RPR robot at
its numerical example. icrgraph derives everything the paper computes by hand: the
sub-mechanisms, their platform centres S and R (equations 2-4), the vector d, and the
reconfiguration R* = S + 2 d with the platform held.
"""

import matplotlib.pyplot as plt

import icrgraph
from icrgraph import plots as plotting

robot = icrgraph.load("baron2018-rpr")
info = icrgraph.topology(robot)
print("mobility, actuators free:", info.mobility_free)
print("kinematic redundancy:", info.kinematic_redundancy)
print("sub-mechanisms, links removed:", [s.removed for s in icrgraph.submechanisms(robot)])

# %%
# The platform centres of the sub-mechanisms: the paper's S (without link 5) and R
# (without link 4), found by Kennedy's theorem from the topology alone.
S = icrgraph.icr_plan(robot, without=[5]).evaluate().xy(1, 7)
R = icrgraph.icr_plan(robot, without=[4]).evaluate().xy(1, 7)
print("S =", S.round(3), " R =", R.round(3))   # the paper: S = (6.65, 3.88), R = (9.33, 8.22)

# %%
# The analysis: every distinct centre, d and the Jacobian indices.
analysis = icrgraph.analyze(robot)
for label, value in analysis.rows()[:12]:
    print(f"{label:32s} {value}")

# %%
# Reconfigure with the paper's lambda = 2, the platform held, and draw before and after.
moved = icrgraph.avoid(robot, lam=2.0)
for name in ("distance", "projective"):
    print(f"{name}: {moved.before.evaluation.values[name][0]:.4f} -> "
          f"{moved.after.evaluation.values[name][0]:.4f}")
axes = plotting.plot_before_after(moved)
plt.tight_layout()
