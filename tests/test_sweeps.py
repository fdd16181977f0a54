"""Sweeps: the spec's samples, resuming after a kill, independence from the executor, the table."""

import os
import re
import sqlite3

import numpy as np
import pytest

from hybridgait.cli import main
from hybridgait.sim.result import StepRecord, WalkResult
from hybridgait.sweeps import (SweepError, apply_overrides, basin_extent, builtin_sweeps, classify, load_sweep,
                               parse_sweep, read_table, run_sweep)
from hybridgait.scenarios import load_scenario


def tiny(**extra):
    data = {"name": "t", "scenario": "paper-fig4", "steps": 2, "set": {"controller.slope_deg": 25.0},
            "axis": [{"key": "controller.kind", "values": ["geometric-pd", "finite-time"]},
                     {"key": "terrain.slope_deg", "values": [25.0, 60.0]},
                     {"key": "plant.scale.M_T", "values": [1.5]}]}
    data.update(extra)
    return parse_sweep(data)


def rows_of(out):
    return read_table(out)[1]


# -- the spec ----------------------------------------------------------------------------
def test_grid_axes_make_the_cartesian_product_in_index_order():
    spec = parse_sweep({"scenario": "paper-fig4", "axis": [
        {"key": "terrain.slope_deg", "start": 0.0, "stop": 2.0, "step": 0.5},
        {"key": "plant.scale.M_T", "start": 0.5, "stop": 1.5, "num": 3}]})
    samples = spec.samples()
    assert len(spec) == 15 and [i for i, _ in samples] == list(range(15))
    assert samples[0][1] == {"terrain.slope_deg": 0.0, "plant.scale.M_T": 0.5}
    assert samples[14][1] == {"terrain.slope_deg": 2.0, "plant.scale.M_T": 1.5}


def test_random_samples_are_reproducible_from_the_seed():
    data = {"scenario": "paper-fig4", "axis": [{"key": "controller.kind", "values": ["geometric-pid", "finite-time"]}],
            "random": {"samples": 5, "seed": 7, "axis": [{"key": "terrain.slope_deg", "low": 10.0, "high": 30.0},
                                                          {"key": "controller.metric", "values": ["paper", "identity"]}]}}
    a, b = parse_sweep(data).samples(), parse_sweep(data).samples()
    assert a == b and len(a) == 10
    assert all(10.0 <= v["terrain.slope_deg"] <= 30.0 for _, v in a)
    other = parse_sweep({**data, "random": {**data["random"], "seed": 8}}).samples()
    assert other != a
    assert parse_sweep(data).spec_hash != parse_sweep({**data, "random": {**data["random"], "seed": 8}}).spec_hash


def test_unknown_keys_are_refused_naming_the_key():
    with pytest.raises(SweepError, match="plant.slope"):
        parse_sweep({"scenario": "paper-fig4", "axis": [{"key": "plant.slope", "values": [1.0]}]})
    with pytest.raises(SweepError, match="unknown key"):
        parse_sweep({"scenario": "paper-fig4", "axes": []})


def test_initial_state_offsets_add_to_the_base_state():
    base = load_scenario("paper-fig2")
    s = apply_overrides(base, {"initial.offset.dq1": 0.25, "initial.offset.q3_deg": -5.0, "terrain.slope_deg": 20.0})
    assert s["initial.dq"] == pytest.approx([1.168 + 0.25, -1.168, 0.0])
    assert s["initial.q_deg"] == pytest.approx([15.0, -15.0, 100.0])
    assert s["terrain.slope_deg"] == 20.0 and base["initial.dq"][0] == 1.168


def test_builtin_sweeps_load_and_the_big_ones_have_ten_thousand_and_a_million_walkers():
    sizes = {name: len(load_sweep(name, max_walkers=None)) for name in builtin_sweeps()}
    assert sizes["uphill-torso-mass"] >= 10_000 and sizes["basin-4d-paper-fig2"] == 32 ** 4
    assert "downhill-torso-mass" in sizes and "basin-paper-fig2" in sizes
    with pytest.raises(SweepError, match="--max-walkers 1048576"):
        load_sweep("basin-4d-paper-fig2")


# -- classification --------------------------------------------------------------------------
def _record(k, t, dq1):
    z = np.zeros(3)
    return StepRecord(index=k, step_time=t, t_impact=t * (k + 1), pre_q=np.array([0.26, -0.26, 1.9]),
                      pre_dq=np.array([dq1, -dq1, 0.0]), pre_z=z, post_q=z, post_dq=z, post_z=z,
                      impulse=np.array([0.0, 1.0]), output_error=np.zeros(2), output_error_rate=np.zeros(2),
                      peak_torque=np.array([3.0, 4.0]), min_swing_foot_height=-0.001 * k, step_length=0.5,
                      stance_force=np.array([10.0 + k, 50.0, 0.3 + 0.1 * k]), peak_power=np.array([1.0, 2.0]),
                      peak_speed=np.array([1.0, 1.0]), footfall=np.array([0.5 * (k + 1), 0.0]), ground_slope=0.0,
                      durations=np.array([t]), domain_force=np.array([[10.0 + k, np.inf]]),
                      domains=(("single_support", t, "touchdown", 10.0 + k, np.inf),))


def test_converged_means_the_last_steps_repeat_within_the_tolerance():
    settled = WalkResult("x", "completed", [_record(k, 0.5, 1.2) for k in range(4)])
    drifting = WalkResult("x", "completed", [_record(k, 0.5 + 0.01 * k, 1.2) for k in range(4)])
    fell = WalkResult("x", "fell", [_record(k, 0.5, 1.2) for k in range(2)])
    assert classify(settled, 4, 1e-3, 3)["status"] == "converged"
    assert classify(drifting, 4, 1e-3, 3)["status"] == "walked"
    row = classify(fell, 4, 1e-3, 3)
    assert row["status"] == "failed" and row["outcome"] == "fell" and row["failed_at_step"] == 2
    assert row["peak_torque"] == 4.0 and row["final_step_time"] == 0.5
    assert row["max_friction_ratio"] == pytest.approx(0.4) and row["min_normal_force"] == 10.0
    assert row["min_swing_foot_height"] == pytest.approx(-0.001) and row["peak_power"] == 2.0


def test_a_limits_profile_names_the_sweep_and_sets_every_sample():
    spec = load_sweep("tiny", "realistic")
    assert spec.name == "tiny-realistic" and spec.fixed["limits.profile"] == "realistic"
    assert spec.spec_hash != load_sweep("tiny").spec_hash


def test_a_table_of_an_earlier_version_gains_the_new_metric_columns(tmp_path):
    """A sweep table written before a metric existed is resumed, its old rows null there."""
    spec = tiny()
    run_sweep(spec, tmp_path, workers=1, chunk_size=1, max_chunks=1)
    con = sqlite3.connect(tmp_path / "sweep.sqlite")
    con.execute("ALTER TABLE samples DROP COLUMN max_friction_ratio")
    con.commit()
    con.close()
    assert run_sweep(spec, tmp_path, workers=1, chunk_size=1).complete
    columns, rows = read_table(tmp_path)
    got = [dict(zip(columns, r)) for r in rows]
    assert len(rows) == len(spec) and got[0]["steps_completed"] > 0 and got[0]["max_friction_ratio"] is None
    later = [(g["steps_completed"] > 0, g["max_friction_ratio"] is not None) for g in got[1:]]
    assert all(walked == has_ratio for walked, has_ratio in later) and any(walked for walked, _ in later)


def test_basin_extent_is_the_connected_set_around_the_centre():
    columns = ["x", "y", "status"]
    rows = [(x, y, "converged" if abs(x) <= 1 and abs(y) <= 1 or (x == 3 and y == 3) else "failed")
            for x in range(-3, 4) for y in range(-3, 4)]
    e = basin_extent(columns, rows, "x", "y")
    assert e["component_size"] == 9 and e["component_box"] == ((-1, 1), (-1, 1))
    assert e["box"] == ((-1, 3), (-1, 3)) and e["x_interval"] == (-1, 1)
    assert e["fraction"] == pytest.approx(10 / 49)



def test_a_slope_sweep_s_headline_is_the_range_around_the_assumed_slope_and_what_ends_it():
    from hybridgait.sweeps.analysis import slope_edges

    status = {-2: "fell", -1: "walked", 0: "converged", 1: "converged", 2: "stance_foot_slips", 3: "converged"}
    rows = [("pid", float(x), c) for x, c in status.items()] + [("pd", 0.0, "fell"), ("pd", 1.0, "converged")]
    edges = slope_edges(["controller.kind", "slope", "status"], rows, "slope")
    assert edges["pid"] == {"around": (-1.0, 1.0), "below": "fell", "above": "stance_foot_slips"}
    assert edges["pd"] == {"around": None, "below": None, "above": None}
    top = slope_edges(["controller.kind", "slope", "status"], [("pid", 0.0, "converged")], "slope")
    assert top["pid"] == {"around": (0.0, 0.0), "below": None, "above": None}      # the grid's ends


# -- running --------------------------------------------------------------------------------
def test_a_killed_sweep_resumes_computing_only_what_is_missing(tmp_path):
    spec = tiny()
    first = run_sweep(spec, tmp_path, workers=1, chunk_size=1, max_chunks=2)   # "killed" after 2 chunks
    assert first.computed == 2 and not first.complete
    before = rows_of(tmp_path)
    again = run_sweep(spec, tmp_path, workers=1, chunk_size=1)
    assert again.computed == len(spec) - 2 and again.complete
    rows = rows_of(tmp_path)
    assert [r[0] for r in rows] == list(range(len(spec)))            # exactly one row per sample
    assert rows[:2] == before                                        # finished rows kept, not recomputed
    con = sqlite3.connect(tmp_path / "sweep.sqlite")
    assert [r[0] for r in con.execute("select computed from runs order by run")] == [2, len(spec) - 2]
    assert run_sweep(spec, tmp_path, workers=1).computed == 0
    statuses = {(r[1], r[2]): r[4] for r in rows}
    assert statuses[("geometric-pd", 25.0)] == "walked" and statuses[("finite-time", 60.0)] == "failed"


def test_a_sweep_killed_by_sigkill_resumes_computing_only_what_is_missing(tmp_path):
    """The command killed outright (SIGKILL: no handler runs) once some rows are stored; the rerun
    computes exactly the missing samples, and the table is that of a run never killed."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "hybridgait", "sweep", "tiny", "--out", str(out), "--workers", "1",
           "--chunk-size", "1", "--no-maps"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300          # a first run may compile the kernels first
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "sweep.sqlite").is_file() and len(_stored(out)) >= 2:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = _stored(out)
    spec = load_sweep("tiny")
    assert 2 <= len(kept) < len(spec), "the sweep was not killed in the middle"
    again = run_sweep(spec, out, workers=1, chunk_size=1)
    assert again.computed == len(spec) - len(kept) and again.complete
    run_sweep(spec, tmp_path / "whole", workers=1, chunk_size=1)
    columns = read_table(out)[0]

    def without_run(rows):               # the run that computed each row: 1 (killed) or 2 (resumed)
        return [tuple(v for c, v in zip(columns, r) if c != "run") for r in rows]

    assert without_run(rows_of(out)) == without_run(rows_of(tmp_path / "whole"))
    runs = {r[0]: r[columns.index("run")] for r in rows_of(out)}
    assert sorted(i for i, run in runs.items() if run == 1) == sorted(i for (i,) in kept)


def _stored(out):
    try:
        return sqlite3.connect(out / "sweep.sqlite").execute("select idx from samples").fetchall()
    except sqlite3.OperationalError:     # the table is not made yet
        return []


def test_a_different_spec_in_the_same_folder_is_refused(tmp_path):
    run_sweep(tiny(), tmp_path, workers=1, max_chunks=1, chunk_size=1)
    with pytest.raises(SweepError, match="spec_hash"):
        run_sweep(tiny(steps=3), tmp_path, workers=1)


def test_the_table_does_not_depend_on_the_workers_or_chunks(tmp_path):
    spec = tiny()
    run_sweep(spec, tmp_path / "one", workers=1, chunk_size=3)
    run_sweep(spec, tmp_path / "two", workers=2, chunk_size=1)
    assert rows_of(tmp_path / "one") == rows_of(tmp_path / "two")


def test_a_dask_local_cluster_gives_the_same_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = tiny()
    run_sweep(spec, tmp_path / "local", workers=1, chunk_size=2)
    threads = (os.cpu_count() or 1) + 1        # not this machine's cores: the run counts the cluster's
    with distributed.LocalCluster(n_workers=threads, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            run = run_sweep(spec, tmp_path / "dask", dask=client, chunk_size=1)
    assert run.executor == "dask" and run.complete and run.workers == threads
    assert rows_of(tmp_path / "local") == rows_of(tmp_path / "dask")


@pytest.mark.slow
def test_a_dask_cluster_of_worker_processes_gives_the_same_table(tmp_path):
    """Each chunk pickled to another process, walked there (its kernels loaded from the cache)."""
    distributed = pytest.importorskip("distributed")
    spec = tiny()
    run_sweep(spec, tmp_path / "local", workers=1, chunk_size=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            run = run_sweep(spec, tmp_path / "dask", dask=client, chunk_size=3)
    assert run.executor == "dask" and run.complete and run.workers == 2
    assert rows_of(tmp_path / "local") == rows_of(tmp_path / "dask")


def test_the_command_line_writes_table_maps_and_summary(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('name = "cli"\nscenario = "paper-fig4"\nsteps = 2\n'
                    '[[axis]]\nkey = "controller.kind"\nvalues = ["geometric-pd", "finite-time"]\n'
                    '[[axis]]\nkey = "terrain.slope_deg"\nvalues = [25.0, 60.0]\n'
                    '[[axis]]\nkey = "plant.scale.M_T"\nvalues = [1.0]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1"]) == 0
    captured = capsys.readouterr()
    assert "4 of 4 rows" in captured.out and "walker" in captured.err      # the bar is on stderr
    assert (out / "outcome_map.png").stat().st_size > 0 and (out / "summary.json").is_file()
    assert "geometric-pd" in captured.out and "25 to 25 deg*" in captured.out


def test_a_basin_sweep_centres_its_offsets_on_the_settled_gait(tmp_path):
    spec = parse_sweep({"name": "b", "scenario": "paper-fig2", "steps": 2, "basin": {"center": "gait", "settle_steps": 2},
                        "convergence": {"tolerance": 0.5, "window": 2},
                        "axis": [{"key": "initial.offset.dq1", "values": [0.0, 3.0]},
                                 {"key": "initial.offset.q3_deg", "values": [0.0]}]})
    run_sweep(spec, tmp_path, workers=1)
    from hybridgait.sweeps import read_meta
    from hybridgait.sweeps.report import summarize

    import json
    center = json.loads(read_meta(tmp_path)["basin_center"])
    assert center["q_deg"][0] == pytest.approx(15.0, abs=1e-6)
    assert len(center["z"]) == 2 and any(center["z"])     # the PID's integrals at the gait, where walkers start
    summary = summarize(spec, tmp_path)
    assert summary["rows"] == 2 and "basin" in summary
    from hybridgait.cli.sweep_cmd import _ranges

    lines = _ranges(summary)                    # what `hybridgait sweep` prints: no panel axis, no panel name
    assert re.match(r"  +\d+% of the grid converges", lines[1]) and "None" not in "\n".join(lines)


def test_an_empty_basin_table_centres_on_the_gait_as_its_default_says():
    """``[basin]`` with no keys is center = "gait", settle_steps = 40: the same rows (``sweep_rows``,
    in memory) as the keys written out, and not those around the scenario's own initial state."""
    from hybridgait.sweeps.runner import sweep_rows

    def rows(basin):
        data = {"scenario": "rimless-wheel", "steps": 4, "axis": [{"key": "initial.offset.dq1", "values": [0.0, 0.5]}]}
        return sweep_rows(parse_sweep({**data, **({} if basin is None else {"basin": basin})}))

    default, written, initial = rows({}), rows({"center": "gait", "settle_steps": 40}), rows(None)
    assert default == written and default != initial


def test_each_row_is_its_scenario_walked_alone(tmp_path):
    """A row of the table is the classification of its sample's scenario walked on its own
    (``hybridgait.simulate``), whichever chunk computed it; the runs record the one walk."""
    from hybridgait import simulate

    spec = tiny()
    run = run_sweep(spec, tmp_path, workers=1, chunk_size=3)
    assert run.path == "compiled" and run.complete
    con = sqlite3.connect(tmp_path / "sweep.sqlite")
    assert [r[0] for r in con.execute("select path from runs")] == ["compiled"]
    columns, rows = read_table(tmp_path)
    fixed = {"controller.slope_deg": 25.0}
    for (i, values), row in zip(spec.samples(), rows):
        alone = simulate(apply_overrides(spec.scenario, {**fixed, **values}), steps=spec.steps, trajectory=False)
        want = classify(alone, spec.steps, spec.tolerance, spec.window)
        got = dict(zip(columns, row))
        assert got["idx"] == i and all(got[k] == v for k, v in values.items())
        for name, value in want.items():
            if isinstance(value, float):
                assert got[name] == pytest.approx(value, rel=1e-12, abs=1e-15), name
            else:
                assert got[name] == value, name


def test_a_sweep_of_the_compass_gait_uses_its_parameters(tmp_path):
    """Robot keys are the base robot's parameters: the compass gait's hip mass m_H, not the
    three-link walker's torso mass; offsets name only coordinates the robot has."""
    from hybridgait import simulate

    data = {"name": "cg", "scenario": "compass-gait", "steps": 3,
            "axis": [{"key": "plant.scale.m_H", "values": [1.0, 1.2]},
                     {"key": "initial.offset.dq1", "values": [0.0, 0.05]}]}
    spec = parse_sweep(data)
    run_sweep(spec, tmp_path, workers=1)
    columns, rows = read_table(tmp_path)
    assert len(rows) == 4
    for (i, values), row in zip(spec.samples(), rows):
        got = dict(zip(columns, row))
        alone = simulate(apply_overrides(spec.scenario, values), steps=3, trajectory=False)
        assert got["status"] in ("walked", "converged") and got["steps_completed"] == 3
        assert got["final_step_time"] == pytest.approx(alone.step_times()[-1], rel=1e-12)
    heavier = [dict(zip(columns, r)) for r in rows if r[columns.index("plant.scale.m_H")] == 1.2]
    assert heavier and all(r["final_step_time"] != rows[0][columns.index("final_step_time")] for r in heavier)
    with pytest.raises(SweepError, match="m_H"):
        parse_sweep({**data, "axis": [{"key": "plant.scale.M_T", "values": [1.5]}]})
    with pytest.raises(SweepError, match="2 coordinates"):
        parse_sweep({**data, "axis": [{"key": "initial.offset.q3_deg", "values": [1.0]}]})
    with pytest.raises(SweepError, match="expected 2 numbers"):
        parse_sweep({**data, "axis": [{"key": "initial.offset.dq", "values": [[0.1, 0.0, 0.0]]}]})


def test_offsets_apply_to_a_scenario_started_on_the_zero_dynamics():
    """rabbit-walk gives its start as a phase rate on Z (no q_deg, dq): a sample without offsets
    keeps that start, one with offsets adds them to the state it gives."""
    base = load_scenario("rabbit-walk")
    plain = apply_overrides(base, {"terrain.slope_deg": 1.0})
    assert "q_deg" not in plain.data["initial"] and plain["terrain.slope_deg"] == 1.0
    setup = base.build()
    moved = apply_overrides(base, {"initial.offset.dq1": 0.25}).build()
    np.testing.assert_allclose(moved.q0, setup.q0, atol=1e-12)
    np.testing.assert_allclose(moved.dq0 - setup.dq0, [0.25, 0, 0, 0, 0], atol=1e-12)


# -- basins of many walkers: early exit, cells, memory -------------------------------------------
def basin_4d(**basin):
    """A 3^4 = 81-walker version of the built-in 4-D basin of the Fig. 2 gait (BDF at 1e-6)."""
    axes = [("q3_deg", 30.0), ("dq1", 1.0), ("dq2", 1.0), ("dq3", 2.0)]
    return parse_sweep({"name": "b4", "scenario": "paper-fig2", "steps": 40,
                        "set": {"simulation.method": "bdf", "simulation.rtol": 1e-6, "simulation.atol": 1e-7},
                        "basin": {"center": "gait", **basin},
                        "axis": [{"key": f"initial.offset.{k}", "start": -w, "stop": w, "num": 3} for k, w in axes]})


@pytest.mark.slow
def test_an_early_exit_basin_classifies_every_walker_as_the_full_run(tmp_path):
    """With early exit a walker that enters the orbit's contraction ball is ``converged``
    (``reached_orbit``) at once; in the full run the same walker walks all its steps, and every
    other walker fails exactly as it does there, in the same step."""
    early = run_sweep(basin_4d(early_exit=True), tmp_path / "early", workers=2)
    full = run_sweep(basin_4d(), tmp_path / "full", workers=2)
    assert early.complete and full.complete
    e = [dict(zip(*t)) for t in [(read_table(tmp_path / "early")[0], r) for r in rows_of(tmp_path / "early")]]
    f = [dict(zip(*t)) for t in [(read_table(tmp_path / "full")[0], r) for r in rows_of(tmp_path / "full")]]
    reached = [a["outcome"] == "reached_orbit" for a in e]
    assert 0 < sum(reached) < len(e) and not any(a["status"] == "invalid" for a in e)
    for a, b, r in zip(e, f, reached):
        if r:
            assert a["status"] == "converged" and a["steps_completed"] < 40
            assert b["outcome"] == "completed" and b["steps_completed"] == 40
        else:
            assert (a["status"], a["outcome"], a["steps_completed"]) == (b["status"], b["outcome"], b["steps_completed"])
    from hybridgait.sweeps.report import summarize, write_figures

    summary = summarize(basin_4d(early_exit=True), tmp_path / "early")
    ball = summary["basin"]["ball"]
    assert ball["radius"] > 0 and ball["worst"] <= ball["bound"] < 1
    paths = write_figures(basin_4d(early_exit=True), tmp_path / "early")
    assert tmp_path / "early" / "basin_pairs.png" in paths


def test_cells_count_the_table_as_the_rows_do(tmp_path):
    """``read_cells`` (SQLite) groups the rows as Python would: counts, the share converged, the
    most frequent category (ties to the first sample), the mean of a metric over its values."""
    from collections import Counter

    from hybridgait.sweeps.store import read_cells

    spec = parse_sweep({"name": "c", "scenario": "paper-fig4", "steps": 2,
                        "axis": [{"key": "controller.kind", "values": ["geometric-pd", "finite-time"]}],
                        "random": {"samples": 6, "seed": 2, "axis": [
                            {"key": "terrain.slope_deg", "values": [25.0, 60.0]},
                            {"key": "initial.offset.dq1", "low": -0.5, "high": 0.5}]}})
    run_sweep(spec, tmp_path, workers=1)
    columns, rows = read_table(tmp_path)
    recs = [dict(zip(columns, r)) for r in rows]
    cells = read_cells(tmp_path, ["controller.kind", "terrain.slope_deg"], ["final_step_time"])
    assert len(cells["keys"]) == 4 and sum(cells["samples"]) == len(spec)
    for k, key in enumerate(cells["keys"]):
        mine = [r for r in recs if (r["controller.kind"], r["terrain.slope_deg"]) == key]
        labels = Counter(r["status"] if r["status"] in ("converged", "walked") else r["outcome"] for r in mine)
        assert cells["category"][k] == labels.most_common(1)[0][0] and cells["samples"][k] == len(mine)
        assert cells["inside"][k] == pytest.approx(sum(r["status"] == "converged" for r in mine) / len(mine))
        times = [r["final_step_time"] for r in mine if r["final_step_time"] is not None]
        assert cells["final_step_time"][k] == pytest.approx(np.mean(times)) if times else np.isnan(
            cells["final_step_time"][k])


def test_a_million_walker_sweep_never_holds_its_samples(tmp_path):
    """The runner makes a chunk's samples when it hands the chunk out: starting a sweep of
    10^6 walkers costs the mask of rows done and the missing indices, not 10^6 samples."""
    import tracemalloc

    spec = parse_sweep({"name": "m", "scenario": "paper-fig4", "steps": 1,
                        "axis": [{"key": "initial.offset.dq1", "start": -0.1, "stop": 0.1, "num": 1000},
                                 {"key": "initial.offset.q3_deg", "start": -1.0, "stop": 1.0, "num": 1000}]},
                       max_walkers=None)
    tracemalloc.start()
    try:
        run = run_sweep(spec, tmp_path, workers=1, chunk_size=4, max_chunks=2)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert run.computed == 8 and run.total == 1_000_000
    assert peak < 40e6            # the old runner's samples and chunks: about 600 MB


def test_early_exit_needs_offsets_as_the_only_axes():
    with pytest.raises(SweepError, match="early_exit.*controller.kind"):
        parse_sweep({"scenario": "paper-fig2", "basin": {"early_exit": True},
                     "axis": [{"key": "controller.kind", "values": ["geometric-pid", "geometric-pd"]},
                              {"key": "initial.offset.dq1", "values": [0.0, 0.1]}]})
    with pytest.raises(SweepError, match="early_exit"):
        parse_sweep({"scenario": "paper-fig2", "basin": {"early_exit": "yes"},
                     "axis": [{"key": "initial.offset.dq1", "values": [0.0]}]})
