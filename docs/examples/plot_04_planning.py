"""
Planning a singularity-free path
================================

The paper's closing line asks for "geometric planners of singularity-free paths". Along a
platform path, icrgraph plans the redundancy (the moving base's angle) so that it never
crosses a singularity and keeps a clearance of the projective measure, beside the
Jacobian-index planner; here also keeping every leg at least 0.2 long.
"""

from pathlib import Path

import matplotlib.pyplot as plt

import icrgraph
from icrgraph import plots as plotting
from icrgraph.analysis._paths import PlatformPath
from icrgraph.analysis._planning import compare

robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
path = PlatformPath.read(here.parent / "planning-path.yaml")   # docs/planning-path.yaml
plans = compare(robot, path, methods=["fixed", "dp", "jacobian"], clearance=0.005,
                inverse_clearance=0.2)
for method, plan in plans.items():
    print(f"{method:9s} smallest clearance {plan.smallest[0]:.4f}, crossed {plan.crossed}, "
          f"nearest leg {plan.inverse.min():.3f}, meets: {plan.meets}")

# %%
plotting.plot_plans(list(plans.values()))
plt.tight_layout()
