"""Every input of ``hybridgait sweep`` is either run or refused at once: exit 2, one line on
stderr naming the problem, no traceback, nothing written. And the maps draw only what was
sampled, in colours that stay apart in colour-blind vision."""

import contextlib
import gc
import io
import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from locks import hold_lock
from timing import within
from hypothesis import given, settings
from hypothesis import strategies as st

from hybridgait.cli import main
from hybridgait.sweeps import SweepError, parse_sweep
from hybridgait.sweeps.budget import memory_needed, physical_memory
from hybridgait.sweeps.lock import LOCK_FILE, folder_lock
from hybridgait.viz.sweep_figures import COLORS, ORDER, Scale

SRC = str(Path(__file__).resolve().parents[1] / "src")


def call(argv):
    """``(exit code, stdout, stderr)`` of the command line run in this process."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def assert_refused(argv, folder, *words):
    """Exit 2, exactly one line on stderr (naming ``words``), nothing on stdout, nothing in ``folder``."""
    before = sorted(p.name for p in folder.iterdir())
    code, out, err = call(argv)
    assert code == 2 and out == "", (code, out, err)
    assert err.count("\n") == 1 and err.startswith("hybridgait: error: "), err
    assert "Traceback" not in err and all(w in err for w in words), err
    assert sorted(p.name for p in folder.iterdir()) == before
    return err


def toml(value):
    """A TOML value (inline tables and arrays): enough to write any parsed sweep back."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{toml(k)} = {toml(v)}" for k, v in value.items()) + "}"


def write_sweep(folder, data):
    path = folder / "s.toml"
    path.write_text("".join(f"{toml(k)} = {toml(v)}\n" for k, v in data.items()), encoding="utf-8")
    return path


# -- 1. size: refused from the counts alone, before anything large exists ---------------------
@pytest.mark.parametrize("extra, words", [
    ({"random": {"samples": 1_000_000_000, "axis": [{"key": "plant.scale.m", "low": 0.5, "high": 1.5}]}},
     ["1,000,000,000 walkers", "--max-walkers"]),
    ({"axis": [{"key": k, "start": 0.0, "stop": 9.99, "num": 1000}
               for k in ("terrain.slope_deg", "plant.scale.m", "plant.scale.M_T")]}, ["1,000,000,000 walkers"]),
    ({"axis": [{"key": "terrain.slope_deg", "start": 0.0, "stop": 45.0, "step": 1e-300}]}, ["too many values"]),
])
def test_a_huge_sweep_is_refused_before_its_samples_exist(tmp_path, extra, words):
    spec = write_sweep(tmp_path, {"name": "huge", "scenario": "paper-fig4", **extra})
    tracemalloc.start()
    try:
        assert_refused(["sweep", str(spec), "--out", str(tmp_path / "out")], tmp_path, *words)
        assert tracemalloc.get_traced_memory()[1] < 50e6
    finally:
        tracemalloc.stop()


def test_max_walkers_raises_the_limit_but_not_past_the_memory(tmp_path):
    walkers = physical_memory() // memory_needed(1, random_axes=1) + 1     # its draws alone would not fit
    spec = write_sweep(tmp_path, {"scenario": "paper-fig4", "random": {
        "samples": walkers, "axis": [{"key": "plant.scale.m", "low": 0.5, "high": 1.5}]}})
    assert_refused(["sweep", str(spec), "--max-walkers", str(walkers), "--out", str(tmp_path / "o")], tmp_path,
                   "memory")
    with pytest.raises(SweepError, match="limit of 5"):
        parse_sweep({"scenario": "paper-fig4", "axis": [{"key": "terrain.slope_deg", "values": [1.0, 2.0, 3.0]},
                                                         {"key": "plant.scale.m", "values": [1.0, 2.0]}]}, max_walkers=5)


def test_the_size_and_estimate_are_printed_before_the_run(tmp_path):
    code, out, err = call(["sweep", "tiny", "--out", str(tmp_path / "o"), "--workers", "1", "--no-maps",
                           "--no-progress"])
    assert code == 0
    lines = err.splitlines()
    assert lines[0].startswith("tiny: 12 walkers of 2 steps")
    assert lines[1].startswith("estimate: about") and "memory" in lines[1] and "on disk" in lines[1]
    table = tmp_path / "o" / "sweep.sqlite"
    with contextlib.closing(sqlite3.connect(table)) as con, con:
        con.execute("DELETE FROM samples WHERE idx >= 7")
    code, out, err = call(["sweep", "tiny", "--out", str(tmp_path / "o"), "--workers", "1", "--no-maps",
                           "--no-progress"])
    assert code == 0
    assert err.splitlines()[1].startswith("estimate for the 5 walkers still to walk: about")


# -- 2. one sweep per folder --------------------------------------------------------------------
def test_a_second_sweep_on_a_busy_folder_is_refused_and_a_killed_one_leaves_no_lock(tmp_path):
    proc = hold_lock(tmp_path)
    try:
        err = assert_refused(["sweep", "tiny", "--out", str(tmp_path), "--workers", "1"], tmp_path,
                             "in use by another sweep", f"pid {proc.pid}")
        assert "sweep.sqlite" not in err
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    with folder_lock(tmp_path):            # the kernel dropped the dead holder's lock
        with folder_lock(tmp_path):        # and this process may take its own lock again
            pass
    assert (tmp_path / LOCK_FILE).is_file()


def test_the_lock_is_held_while_a_sweep_runs(tmp_path):
    with folder_lock(tmp_path):
        proc = subprocess.run([sys.executable, "-c", f"import sys; sys.path.insert(0, {SRC!r})\n"
                               "from hybridgait.sweeps.lock import folder_lock\n"
                               f"with folder_lock({str(tmp_path)!r}): pass"], capture_output=True, text=True)
    assert proc.returncode != 0 and "FolderLocked" in proc.stderr and f"pid {os.getpid()}" in proc.stderr


# -- 3. dask: one line, within the timeout, nothing left behind ---------------------------------
def test_an_unreachable_dask_scheduler_is_one_line_and_leaves_nothing(tmp_path):
    pytest.importorskip("distributed")
    t = time.perf_counter()
    assert_refused(["sweep", "tiny", "--dask", "tcp://127.0.0.1:1", "--dask-timeout", "1", "--out",
                    str(tmp_path / "out")], tmp_path, "cannot reach the dask scheduler", "tcp://127.0.0.1:1")
    assert time.perf_counter() - t < within(10)
    assert_refused(["sweep", "tiny", "--dask", "no-port", "--out", str(tmp_path / "out")], tmp_path, "no-port")


def test_a_dask_scheduler_without_workers_is_one_line_and_leaves_nothing(tmp_path):
    distributed = pytest.importorskip("distributed")
    # a Client that failed to connect in an earlier test closes itself when it is collected;
    # collected while this in-process cluster runs, its close waited for good (seen once)
    gc.collect()
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cluster:
        assert_refused(["sweep", "tiny", "--dask", cluster.scheduler_address, "--dask-timeout", "1", "--out",
                        str(tmp_path / "out")], tmp_path, "has no workers")


# -- 4. options and output folders ----------------------------------------------------------------
@pytest.mark.parametrize("options, words", [
    (["--workers", "-2"], ["--workers"]), (["--workers", "0"], ["--workers"]), (["--workers", "100000"], ["--workers"]),
    (["--chunk-size", "0"], ["--chunk-size"]), (["--chunk-size", "-5"], ["--chunk-size"]),
    (["--max-walkers", "0"], ["--max-walkers"]), (["--dask-timeout", "-1"], ["--dask-timeout"]),
    (["--dask-timeout", "nan"], ["--dask-timeout"]),
])
def test_bad_options_are_one_line(tmp_path, options, words):
    assert_refused(["sweep", "tiny", "--out", str(tmp_path / "out"), *options], tmp_path, *words)


def test_an_unusable_out_folder_is_one_line_before_any_work(tmp_path):
    (tmp_path / "file").write_text("x")
    assert_refused(["sweep", "tiny", "--out", str(tmp_path / "file")], tmp_path, "not a folder")
    assert_refused(["sweep", "tiny", "--out", str(tmp_path / "file" / "sub")], tmp_path, "not a folder")
    if os.geteuid() != 0:                    # root writes into read-only folders
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o555)
        assert_refused(["sweep", "tiny", "--out", str(ro)], tmp_path, "not writable")
        assert_refused(["sweep", "tiny", "--out", str(ro / "a" / "b")], tmp_path, "not writable")


# -- 4. every key of a sweep file ------------------------------------------------------------------
BASE = {"name": "p", "description": "d", "scenario": "paper-fig4", "steps": 3, "chunk_size": 2,
        "set": {"controller.slope_deg": 25.0},
        "axis": [{"key": "controller.kind", "values": ["geometric-pd", "finite-time"]},
                 {"key": "terrain.slope_deg", "start": 20.0, "stop": 25.0, "step": 5.0},
                 {"key": "plant.scale.M_T", "start": 1.0, "stop": 1.5, "num": 2}],
        "random": {"samples": 2, "seed": 1, "axis": [{"key": "plant.scale.m", "low": 0.9, "high": 1.1},
                                                      {"key": "controller.metric", "values": ["paper", "identity"]}]},
        "convergence": {"tolerance": 1e-3, "window": 2},
        "maps": {"x": "terrain.slope_deg", "y": "plant.scale.M_T", "panel": "controller.kind"},
        "basin": {"center": "gait", "settle_steps": 3}}

def texts(**kw):
    """Strings TOML can hold as they are (no surrogates, no control characters)."""
    return st.text(st.characters(blacklist_categories=("Cs", "Cc")), **kw)


scalars = st.one_of(st.booleans(), st.integers(-10**6, 10**6), st.floats(), texts(max_size=6))
anything = st.recursive(scalars, lambda c: st.lists(c, max_size=3) | st.dictionaries(texts(max_size=4), c, max_size=2),
                        max_leaves=4)


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _int(v):
    return isinstance(v, int) and not isinstance(v, bool)


not_number = anything.filter(lambda v: not _finite(v))
not_text = anything.filter(lambda v: not isinstance(v, str))
not_table = anything.filter(lambda v: not isinstance(v, dict))


def not_int(low, high=None):
    """Anything but an integer in ``low .. high``."""
    bad = [anything.filter(lambda v: not _int(v)), st.integers(-10**6, low - 1)]
    return st.one_of(*bad, *([st.integers(high + 1, 10**6)] if high is not None else []))


not_positive = st.one_of(not_number, st.floats(-1e9, 0.0))
not_key = st.one_of(not_text, texts(max_size=12).filter(lambda k: "." not in k or k.startswith(".")))
not_values = st.one_of(anything.filter(lambda v: not isinstance(v, list)), st.just([]))

BAD = {  # path into BASE -> values that must be refused there
    ("name",): st.one_of(not_text, st.sampled_from(["", ".", "..", "a/b", "a\\b"])),
    ("description",): not_text, ("scenario",): st.one_of(not_text, st.just("no-such-scenario")),
    ("steps",): not_int(1), ("chunk_size",): not_int(1),
    ("set",): not_table, ("set", "controller.slope_deg"): st.one_of(not_number, st.floats(60.001, 1e9)),
    ("axis",): anything.filter(lambda v: not isinstance(v, list) or not all(isinstance(t, dict) for t in v)),
    ("axis", 0, "key"): not_key, ("axis", 0, "values"): st.one_of(not_values, st.lists(st.floats(), min_size=1)),
    ("axis", 1, "start"): not_number, ("axis", 1, "stop"): st.one_of(not_number, st.floats(-1e9, 19.99)),
    ("axis", 1, "step"): not_positive, ("axis", 2, "num"): not_int(1), ("axis", 2, "key"): not_key,
    ("random",): not_table, ("random", "samples"): not_int(1), ("random", "seed"): not_int(0),
    ("random", "axis"): st.one_of(not_values, st.lists(not_table, min_size=1)),
    ("random", "axis", 0, "low"): not_number, ("random", "axis", 0, "high"): st.one_of(not_number, st.floats(-1e9, 0.9)),
    ("random", "axis", 1, "values"): not_values, ("random", "axis", 1, "key"): not_key,
    ("convergence",): not_table, ("convergence", "tolerance"): not_positive, ("convergence", "window"): not_int(2, 3),
    ("maps",): not_table, ("maps", "x"): st.one_of(not_text, st.just("plant.scale.M_H")),
    ("maps", "y"): st.one_of(not_text, st.just("terrain.slope_deg")), ("maps", "panel"): st.one_of(not_text, st.just("plant.scale.m")),
    ("basin",): not_table, ("basin", "center"): anything.filter(lambda v: v not in ("gait", "initial")),
    ("basin", "settle_steps"): not_int(1),
}
TABLES = [(), ("set",), ("axis", 0), ("axis", 1), ("random",), ("random", "axis", 0), ("convergence",), ("maps",),
          ("basin",)]
KNOWN = {"key", "values", "start", "stop", "step", "num", "low", "high", "samples", "seed", "axis", "tolerance",
         "window", "x", "y", "panel", "center", "settle_steps", "set", "random", "convergence", "maps", "basin",
         "name", "description", "scenario", "steps", "chunk_size", "controller.slope_deg"}
CONFLICTS = [  # keys that would have no effect together
    ("axis", 1, "values", [20.0]), ("axis", 1, "num", 3), ("random", "axis", 0, "values", [1.0]),
    ("set", "terrain.slope_deg", 10.0), ("set", "simulation.steps", 5), ("set", "initial.dq", [0.0, 0.0, 0.0]),
    ("basin", "center", "initial"), ("axis", 0, "values", ["finite-time", "finite-time"]),
]


def _copy(data):
    return json.loads(json.dumps(data))


def _put(data, path, value):
    target = data
    for p in path[:-1]:
        target = target[p]
    target[path[-1]] = value


@st.composite
def bad_sweeps(draw):
    data = _copy(BASE)
    how = draw(st.sampled_from(["value", "unknown key", "conflict", "random without axes"]))
    if how == "value":
        path = draw(st.sampled_from(sorted(BAD, key=str)))
        _put(data, path, draw(BAD[path]))
    elif how == "unknown key":
        table = draw(st.sampled_from(TABLES))
        name = st.text(st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=8)  # newlines too
        _put(data, table + (draw(name.filter(lambda k: k not in KNOWN)),), draw(anything))
    elif how == "conflict":
        *path, value = draw(st.sampled_from(CONFLICTS))
        _put(data, tuple(path), value)
    else:
        del data["random"]["axis"]
    return data


def test_the_base_of_the_property_test_is_a_valid_sweep():
    assert len(parse_sweep(_copy(BASE))) == 2 * 2 * 2 * 2


@settings(max_examples=150, deadline=None)
@given(data=bad_sweeps())
def test_any_bad_value_of_any_sweep_key_is_one_line_exit_2_and_writes_nothing(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("bad")
    spec = write_sweep(folder, data)
    assert_refused(["sweep", str(spec), "--out", str(folder / "out"), "--workers", "1"], folder)


# -- 5. the maps ----------------------------------------------------------------------------------
def test_a_non_uniform_axis_is_drawn_as_labelled_cells_covering_only_sampled_values():
    slopes = Scale([20.0, 25.0, 60.0, 25.0])
    assert not slopes.to_scale and slopes.values == [20.0, 25.0, 60.0]
    assert list(slopes.edges) == [-0.5, 0.5, 1.5, 2.5]          # three equal cells, one per value
    assert slopes.at(25.0) == 1.0 and slopes.at(42.5) == pytest.approx(1.5)
    ticks = []
    assert "not to scale" in slopes.label(lambda t, labels: ticks.append(labels), "terrain.slope_deg")
    assert ticks == [["20", "25", "60"]]
    uniform = Scale([0.5, 1.0, 1.5, 2.0])
    assert uniform.to_scale and list(uniform.edges) == [0.25, 0.75, 1.25, 1.75, 2.25]
    assert uniform.label(lambda *a: pytest.fail("a uniform axis keeps its own ticks"), "k") == "k"
    assert list(Scale(["paper", "identity"]).edges) == [-0.5, 0.5, 1.5]


def _lab(hexes, matrix):
    """CIELAB of sRGB colours seen through a colour-vision matrix on linear RGB (Machado 2009)."""
    c = np.array([[int(h[i:i + 2], 16) / 255 for i in (1, 3, 5)] for h in hexes])
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    lin = np.clip(lin @ np.asarray(matrix).T, 0, 1)
    xyz = lin @ np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]).T
    xyz = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > 0.008856, np.cbrt(xyz), 7.787 * xyz + 16 / 116)
    return np.stack([116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])], -1)


VISIONS = {"normal": np.eye(3),
           "protanopia": [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216], [-0.003882, -0.048116, 1.051998]],
           "deuteranopia": [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.011820, 0.042940, 0.968881]],
           "tritanopia": [[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.147602], [0.004733, 0.691367, 0.303900]]}


@pytest.mark.parametrize("vision", VISIONS)
def test_every_outcome_has_its_own_colour_in_colour_blind_vision(vision):
    assert set(COLORS) == set(ORDER)
    lab = _lab([COLORS[c] for c in ORDER], VISIONS[vision])
    d = np.linalg.norm(lab[:, None] - lab[None], axis=-1) + 1e9 * np.eye(len(ORDER))
    i, j = np.unravel_index(np.argmin(d), d.shape)
    assert d[i, j] > 9, (vision, ORDER[i], ORDER[j], d[i, j])


# -- Ctrl-C -----------------------------------------------------------------------------------------
def test_ctrl_c_stops_a_sweep_within_a_second_keeping_its_rows(tmp_path):
    """SIGINT to the coordinating process (its workers go with it), as soon as rows are stored."""
    code = (f"import signal, sys; sys.path.insert(0, {SRC!r}); signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "from hybridgait.cli import main\n"
            f"sys.exit(main(['sweep', 'uphill-torso-mass', '--out', {str(tmp_path)!r}, '--workers', '2', '--no-maps', "
            "'--chunk-size', '4']))")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    table, deadline = tmp_path / "sweep.sqlite", time.monotonic() + 300
    while time.monotonic() < deadline and not (table.is_file() and len(rows_in(table)) >= 8):
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    t = time.monotonic()
    assert proc.wait(timeout=30) == 130 and time.monotonic() - t < within(1.5)
    assert len(rows_in(table)) >= 8


def rows_in(table):
    import sqlite3

    try:
        con = sqlite3.connect(table)
        return con.execute("select idx from samples").fetchall()
    except sqlite3.OperationalError:     # the table is not made yet
        return []
    finally:
        con.close()


def test_a_sweep_of_more_steps_than_a_walk_may_take_is_refused():
    from hybridgait.sim.options import MAX_STEPS

    with pytest.raises(SweepError, match="steps: must be at most"):
        parse_sweep({"scenario": "paper-fig4", "steps": MAX_STEPS + 1,
                     "axis": [{"key": "terrain.slope_deg", "values": [20.0]}]})
