"""Parameter sweeps and basins of attraction: sweep files, chunked evaluation, the SQLite table.

``run_sweep(spec, out)`` runs a sweep (a built-in name, a TOML path or a ``SweepSpec``) and
writes ``out/sweep.sqlite``; ``read_table(out)`` reads it back; ``basin_extent`` and
``holding_ranges`` summarize it; ``hybridgait.viz.sweep_figures`` draws it.
"""

from .analysis import basin_extent, holding_ranges
from .evaluate import STATUSES, apply_overrides, classify, evaluate_chunk
from .runner import Progress, SweepRun, run_sweep
from .spec import OFFSET_KEYS, SweepError, SweepSpec, builtin_sweeps, load_sweep, parse_sweep
from .store import TABLE_FILE, read_meta, read_table

__all__ = ["run_sweep", "Progress", "SweepRun", "SweepSpec", "SweepError", "load_sweep", "parse_sweep",
           "builtin_sweeps", "read_table", "read_meta", "TABLE_FILE", "evaluate_chunk", "classify",
           "apply_overrides", "STATUSES", "OFFSET_KEYS", "basin_extent", "holding_ranges"]
