"""
A sweep on a Dask cluster, resumed after an interruption
========================================================

A sweep walks one scenario with some keys changed, one walker per sample, and writes a row per
walker into a crash-safe SQLite table as chunks finish. Here 234 walkers of the paper's
three-link robot (two controllers x true slope x torso-mass multiplier, the controller assuming
25 deg) run on a local Dask cluster; the first run stops after a few chunks, as if it had been
killed, and the second computes only the rows that are missing.
"""

# %%
# The sweep, from a TOML string
# -----------------------------
# The same format as a sweep file (docs/sweeps.md); ``parse_sweep`` checks every key.
import logging
import tempfile
import tomllib
from collections import Counter

import distributed
import matplotlib.pyplot as plt

from hybridgait.sweeps import parse_sweep, read_table, run_sweep
from hybridgait.viz.sweep_figures import outcome_map

spec = parse_sweep(tomllib.loads("""
name = "slope-mass"
scenario = "paper-fig4"
steps = 10
[set]
"controller.slope_deg" = 25.0
[[axis]]
key = "controller.kind"
values = ["geometric-pid", "finite-time"]
[[axis]]
key = "terrain.slope_deg"
start = 10.0
stop = 40.0
step = 2.5
[[axis]]
key = "plant.scale.M_T"
start = 0.5
stop = 1.5
step = 0.125
"""))
print(f"{spec.name}: {len(spec)} walkers of {spec.steps} steps; axes {spec.keys}")

# %%
# Run, interrupt, resume
# ----------------------
# ``max_chunks`` stops the first run after 8 chunks: the table then holds those rows, as it
# would after a kill. The second call with the same folder finds them and computes the rest.
# The cluster's workers are threads of this process (``processes=False``): nothing to start
# or pickle, and no ``if __name__ == "__main__"`` guard needed. To scale up, pass a real
# cluster, ``run_sweep(spec, out, dask="tcp://scheduler:8786")`` (or ``hybridgait sweep FILE
# --dask ADDRESS``), and make the axes finer or the steps more. (Dask's own log is silenced: as
# a cluster shuts down it may log a closed connection, with its traceback, which is not ours.)
out = tempfile.mkdtemp(prefix="slope-mass-")   # the table stays there for the map below
with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None,
                              silence_logs=logging.CRITICAL) as cluster, distributed.Client(cluster) as client:
    first = run_sweep(spec, out, dask=client, max_chunks=8)
    second = run_sweep(spec, out, dask=client)
for label, run in (("interrupted", first), ("resumed", second)):
    print(f"{label:>11}: computed {run.computed}, done {run.done} of {run.total} "
          f"({run.executor}, chunks of {run.chunk_size}, {run.wall_s:.1f} s)")
columns, rows = read_table(out)
recs = [dict(zip(columns, r)) for r in rows]
print("rows per run:", dict(Counter(r["run"] for r in recs)))
print("outcomes:", dict(Counter(r["status"] if r["status"] != "failed" else r["outcome"] for r in recs)))

# %%
# The outcome map
# ---------------
# ``outcome_map`` reads the table in ``out`` and draws one panel per controller, green where
# the walker lasted all steps and otherwise how it failed (``hybridgait sweep`` writes it as
# ``outcome_map.png``).
outcome_map(out, "terrain.slope_deg", "plant.scale.M_T", panel="controller.kind", title=spec.name)
plt.show()
