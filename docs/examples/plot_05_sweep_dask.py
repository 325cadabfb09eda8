"""
Sweeps, on Dask
===============

A parameter study (platform poses × redundant parameters × design offsets) runs in
resumable chunks: serially, on a process pool, or on Dask (a local cluster here, or the
address of a scheduler). Finished chunks are kept on disk and not redone.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from icrgraph.analysis._sweep import SweepSpec, run_sweep

spec = SweepSpec.from_dict({
    "mechanism": "baron2018-rpr",
    "poses": {"x": np.linspace(5, 10, 21).tolist(), "y": np.linspace(3, 8, 21).tolist()},
    "redundant": {"P3": [120.0, 135.0, 150.0]},
    "measure": "distance", "chunk": 400})
folder = Path(tempfile.mkdtemp()) / "sweep"
try:   # a Dask cluster in this process (threads); Client("tcp://...") for a real one
    from distributed import Client, LocalCluster

    client = Client(LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                                 dashboard_address=None))
except ImportError:   # no Dask here: the same sweep serially
    client = None
try:
    values = run_sweep(spec, folder, executor=client and client.get_executor(),
                       progress=False)
finally:
    if client is not None:
        client.close()
print("shape", values.shape, "(designs, poses, P3 values)")

# %%
best = np.nanmax(values[0], axis=-1).reshape(21, 21)   # x by y
plt.imshow(best.T, origin="lower", extent=(5, 10, 3, 8))
plt.colorbar(label="distance, best of three P3 values")
plt.xlabel("x")
plt.ylabel("y")
