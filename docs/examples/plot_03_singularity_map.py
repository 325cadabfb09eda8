"""
Singularity maps
================

The geometric distance to singularity over platform positions: the smallest spread of the
sub-mechanisms' platform centres, in units of length, zero on the singularity curves. For
the 3-RPR robot, at the file's orientation; and the legs' distance to their own (inverse)
singularities.
"""

import matplotlib.pyplot as plt
import numpy as np

import icrgraph
from icrgraph import plots as plotting
from icrgraph.analysis._maps import singularity_map

robot = icrgraph.Robot.of(icrgraph.load("3rpr"))
direct = singularity_map(robot, grid=60)
inverse = singularity_map(robot, grid=60, kind="inverse")
reachable = np.isfinite(direct.values)
print(f"{reachable.mean():.0%} of the grid reachable; distance up to "
      f"{np.nanmax(direct.values):.3f}, legs up to {np.nanmax(inverse.values):.3f} from their "
      "singularities")
fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
plotting.plot_singularity_map(direct, axes[0])
plotting.plot_singularity_map(inverse, axes[1])
plt.tight_layout()
