"""Every command survives every input and says what it did: falls drawn and reported, paths and
numbers refused before any work (one line, exit 2, nothing written), progress and Ctrl-C, steps
numbered from 1, and random bad values for every scenario key. The CLI runs in-process
(``hybridgait.cli.main``), its output captured."""

import os
import time

import numpy as np
import pytest
from timing import within
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hybridgait
from hybridgait.cli import common, main
from hybridgait.cli.orbit_cmd import multiplier_text
from hybridgait.scenarios import ScenarioError
from hybridgait.scenarios.schema import ROBOT_PARAMETER_SECTIONS, SCHEMA, number, positive
from hybridgait.sim.walk import _next_chunk
from hybridgait.viz.step_columns import STEP_COLUMNS, step_cells, text_table

#: overrides that end a paper-fig4 walk in each way a swing can end early
FALLS = {"fell": ["--set", "terrain.slope_deg=45"],
         "no_impact": ["--set", "simulation.max_step_time=0.1"],
         "step_limit_exceeded": ["--set", "controller.kd=1e7", "--set", "simulation.max_rk_steps=2000"]}


def cli(capsys, *args):
    """``(exit code, stdout, stderr)`` of ``hybridgait ARGS``; stderr without the line that says
    what compiles, which comes only where something is not yet compiled."""
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:       # argparse's own refusals
        code = exc.code
    out = capsys.readouterr()
    err = "".join(line for line in out.err.splitlines(keepends=True) if not line.startswith("hybridgait: compiling "))
    return code, out.out, err


def assert_refused(code, err, *words):
    assert code == 2 and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("hybridgait: error: "), err
    for w in words:
        assert w in err, err


def files_under(path):
    return sorted(p.relative_to(path) for p in path.rglob("*"))


# -- 1. falls ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def falls():
    """Each early ending's walk (3 steps asked), with its scenario."""
    out = {}
    for outcome, args in FALLS.items():
        overrides = dict(hybridgait.scenarios.parse_override(a) for a in args[1::2])
        scenario = hybridgait.load_scenario("paper-fig4").with_overrides(overrides)
        out[outcome] = scenario, hybridgait.simulate(scenario, steps=3)
    return out


@pytest.mark.parametrize("outcome", FALLS)
def test_a_fall_is_reported_drawn_and_stripped(capsys, tmp_path, falls, outcome):
    _, result = falls[outcome]
    assert result.outcome == outcome and result.steps_completed < 3
    html = tmp_path / "f.html"
    code, out, err = cli(capsys, "report", "paper-fig4", *FALLS[outcome], "--steps", 3, "--out", html)
    assert code == 0 and f"wrote {html}" in out, err
    assert result.headline() in html.read_text()
    strip = tmp_path / "s.png"
    code, out, err = cli(capsys, "animate", "paper-fig4", *FALLS[outcome], "--steps", 3, "--strip", "--out", strip)
    assert code == 0 and strip.stat().st_size > 1000, err
    assert f"note: paper-fig4: {result.headline()}" in err


@pytest.mark.parametrize("outcome", FALLS)
def test_the_last_frame_of_a_fall_says_how_it_ended(falls, outcome):
    from hybridgait.viz.animation import WalkScene

    scenario, result = falls[outcome]
    scene = WalkScene(result, scenario.plant_model())
    try:
        phases = result.steps_completed + 1          # the swing it ended in
        scene.draw(result.trajectory.t[-1])
        assert scene.clock.get_text().endswith(f"step {phases:2d} / {phases}")
        assert scene.impact_text.get_text() == f"{outcome.replace('_', ' ')} in step {phases}"
        scene.draw(result.trajectory.t[-1] - 0.01)
        assert "in step" not in scene.impact_text.get_text()
    finally:
        scene.close()


def test_a_completed_walk_has_no_ending_on_its_last_frame():
    from hybridgait.viz.animation import WalkScene

    scenario = hybridgait.load_scenario("paper-fig4")
    result = hybridgait.simulate(scenario, steps=2)
    scene = WalkScene(result, scenario.plant_model())
    scene.draw(result.trajectory.t[-1])
    assert scene.clock.get_text().endswith("step  2 / 2") and "in step" not in scene.impact_text.get_text()
    scene.close()


def test_animate_says_when_the_mp4_is_skipped(capsys, tmp_path, monkeypatch):
    import hybridgait.viz.animation as animation

    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    gif = tmp_path / "w.gif"
    code, out, err = cli(capsys, "animate", "paper-fig4", "--steps", 1, "--fps", 5, "--out", gif)
    assert code == 0 and gif.exists() and not gif.with_suffix(".mp4").exists(), err
    assert "ffmpeg is not on PATH: no MP4 written" in err
    code, _, err = cli(capsys, "animate", "paper-fig4", "--steps", 1, "--fps", 5, "--no-mp4", "--out", gif)
    assert code == 0 and err == ""                  # asked for no MP4: nothing to say


# -- 2. paths, before any work ------------------------------------------------------------
@pytest.fixture()
def no_work(monkeypatch):
    """Any walk, orbit search or reproduction fails the test: the refusal must come first."""
    def forbidden(*a, **k):
        raise AssertionError("work started before the arguments were checked")

    import hybridgait.analysis
    import hybridgait.analysis.reproduce

    monkeypatch.setattr(common, "simulate", forbidden)
    monkeypatch.setattr(hybridgait.kernel, "compile_all", forbidden)
    monkeypatch.setattr(hybridgait.analysis, "find_orbit", forbidden)
    monkeypatch.setattr(hybridgait.analysis.reproduce, "reproduce", forbidden)


@pytest.mark.parametrize("command", [["simulate", "paper-fig4", "--steps", "2"], ["orbit", "paper-fig4"],
                                     ["reproduce"]])
@pytest.mark.parametrize("where", ["a file", "under a file"])
def test_output_folders_are_checked_first(capsys, tmp_path, no_work, command, where):
    afile = tmp_path / "afile"
    afile.write_text("x")
    out = afile if where == "a file" else afile / "sub"
    code, _, err = cli(capsys, *command, "--out", out)
    assert_refused(code, err, str(out))
    assert files_under(tmp_path) == [afile.relative_to(tmp_path)]


@pytest.mark.parametrize("command", [["animate", "paper-fig4"], ["animate", "paper-fig4", "--strip"],
                                     ["report", "paper-fig4"]])
def test_output_files_are_checked_first(capsys, tmp_path, no_work, command):
    suffix = {"animate": ".gif", "report": ".html"}[command[0]] if "--strip" not in command else ".png"
    for out, words in [(tmp_path / "missing" / f"x{suffix}", "does not exist"),
                       (tmp_path / f"folder{suffix}", "is a folder")]:
        if words == "is a folder":
            out.mkdir()
        code, _, err = cli(capsys, *command, "--out", out)
        assert_refused(code, err, str(out), words)
    assert files_under(tmp_path) == [tmp_path.joinpath(f"folder{suffix}").relative_to(tmp_path)]


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a read-only folder")
def test_a_read_only_folder_is_refused(capsys, tmp_path, no_work):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        code, _, err = cli(capsys, "simulate", "--out", ro / "out")
        assert_refused(code, err, "not writable")
        code, _, err = cli(capsys, "report", "paper-fig4", "--out", ro / "r.html")
        assert_refused(code, err, "not writable")
    finally:
        ro.chmod(0o755)


def test_a_results_folder_report_checks_its_output(capsys, tmp_path):
    code, _, err = cli(capsys, "report", tmp_path, "--out", tmp_path / "no" / "r.html")
    assert_refused(code, err, "does not exist")
    code, _, err = cli(capsys, "report", tmp_path, "--limits", "realistic")
    assert_refused(code, err, "results folder")


# -- 3. progress, Ctrl-C, the trajectory's size ---------------------------------------------
def test_chunks_last_about_the_time_asked_and_change_nothing():
    scenario = hybridgait.load_scenario("grizzle2001")
    setup = scenario.build(1500)
    times = []
    timed = hybridgait.walk(setup.problem, setup.q0, setup.dq0, 1500, phase=setup.phase, name="g",
                            progress=lambda done: times.append((time.perf_counter(), done)), chunk_seconds=0.05)
    gaps = np.diff([t for t, _ in times])
    assert len(times) > 5 and gaps.max() < within(0.5)      # Ctrl-C is seen well within a second
    fixed = hybridgait.walk(setup.problem, setup.q0, setup.dq0, 1500, phase=setup.phase, name="g")
    assert fixed.walked
    assert [s.t_impact for s in timed.steps] == [s.t_impact for s in fixed.steps]
    assert np.array_equal(timed.final_state, fixed.final_state)
    assert _next_chunk(1, 0.0, 0.1, 500) == 10 and _next_chunk(100, 1.0, 0.1, 500) == 10
    assert _next_chunk(100, 0.01, 0.1, 500) == 500 and _next_chunk(3, 100.0, 0.1, 500) == 1


def test_ctrl_c_stops_a_long_walk_with_one_line(capsys, monkeypatch):
    calls = []

    def interrupt(self, done):
        calls.append(done)
        if len(calls) == 3:
            raise KeyboardInterrupt

    monkeypatch.setattr(common.Progress, "__call__", interrupt)
    code, out, err = cli(capsys, "simulate", "paper-fig4", "--steps", 1000000)
    assert code == 130 and out == ""
    assert err.strip() == f"hybridgait: interrupted after {calls[-1]} steps, nothing written"


def test_no_progress_bar_off_a_terminal(capsys, tmp_path):
    code, out, err = cli(capsys, "simulate", "paper-fig4", "--steps", 3)
    assert code == 0 and err == ""
    code, out, err = cli(capsys, "sweep", "tiny", "--out", tmp_path / "s", "--workers", 1, "--no-maps")
    assert code == 0 and "walker/s" not in err
    code, out, err = cli(capsys, "sweep", "tiny", "--out", tmp_path / "t", "--workers", 1, "--no-maps", "--progress")
    assert code == 0 and "walker/s" in err         # asked for: shown off a terminal too


@pytest.mark.parametrize("args, words", [
    (["simulate", "--steps", 20000, "--out", "o"], ["simulation.sample_dt", "simulation.max_step_time"]),
    (["animate", "--set", "simulation.max_step_time=3600"], ["simulation.sample_dt"]),
    (["report", "--set", "simulation.sample_dt=1e-9"], ["simulation.sample_dt", "at least"]),
    (["simulate", "--set", "simulation.max_step_time=1e308"], ["simulation.max_step_time", "at most 3600"]),
])
def test_a_trajectory_too_large_is_refused(capsys, tmp_path, monkeypatch, no_work, args, words):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli(capsys, *args)
    assert_refused(code, err, *words)
    assert files_under(tmp_path) == []


# -- 4. numbers ---------------------------------------------------------------------------
@pytest.mark.parametrize("args, words", [
    (["simulate", "--steps", 0], ["--steps", "got 0"]),
    (["simulate", "--steps", 10**7], ["--steps", "1000000"]),
    (["report", "--steps", -3], ["--steps"]),
    (["orbit", "--warmup", -5], ["--warmup", "got -5"]),
    (["orbit", "--warmup", 0], ["--warmup"]),
    (["animate", "--fps", 0], ["--fps"]),
    (["animate", "--fps", "nan"], ["--fps", "nan"]),
    (["animate", "--strip", "--per-step", 0], ["--per-step"]),
    (["animate", "--strip", "--per-step", 10**6], ["--per-step"]),
    (["animate", "--strip", "--strip-steps", "3:1"], ["--strip-steps"]),
    (["animate", "--strip", "--strip-steps", "0:1"], ["--strip-steps"]),
    (["animate", "--strip", "--steps", 3, "--strip-steps", "4:5"], ["--strip-steps", "1..3"]),
    (["reproduce", "--jobs", 0], ["--jobs"]),
    (["reproduce", "--monte-carlo", 0], ["--monte-carlo"]),
    (["reproduce", "--seed", -1], ["--seed"]),
    (["reproduce", "--slope-min", -90], ["--slope-min"]),
    (["reproduce", "--slope-min", 10, "--slope-max", 0], ["--slope-max"]),
    (["reproduce", "--fig2-steps", 0], ["--fig2-steps"]),
    (["simulate", "--set", "plant.scale.M_T=1e308"], ["plant.scale.M_T = 1e+308", "robot.M_T = 3", "overflows"]),
    (["simulate", "--set", "simulation.steps=100000000"], ["simulation.steps", "at most"]),
])
def test_numbers_out_of_range_are_refused_first(capsys, tmp_path, monkeypatch, no_work, args, words):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli(capsys, *args)
    assert_refused(code, err, *words)
    assert files_under(tmp_path) == []


def test_a_strip_past_the_fall_is_refused_after_the_walk(capsys, tmp_path):
    out = tmp_path / "s.png"
    code, _, err = cli(capsys, "animate", *FALLS["fell"], "--steps", 3, "--strip", "--strip-steps", "3:3", "--out", out)
    assert code == 2 and "fell after 1 step" in err and "1..2" in err and not out.exists()
    assert err.splitlines()[-1].startswith("hybridgait: error: ") and "Traceback" not in err


# -- 5. orbit's failures ------------------------------------------------------------------
def test_orbit_says_why_it_failed_on_stderr(capsys):
    code, out, err = cli(capsys, "orbit", "paper-fig4", "--set", "terrain.slope_deg=45", "--warmup", 3)
    assert code == 1 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("hybridgait: no periodic gait found: ")
    assert "fell" in err and "paper-fig4:" in out


def test_multipliers_print_as_people_read_them():
    assert multiplier_text({"re": 0.953541, "im": 0.0, "abs": 0.953541}) == "+0.95354"
    assert multiplier_text({"re": -1e-9, "im": 1e-12, "abs": 1e-9}) == "+0.00000"
    assert multiplier_text({"re": 0.3, "im": -0.4, "abs": 0.5}) == "+0.30000-0.40000j (|0.50000|)"


# -- 6. steps from 1, formats, units, legend ------------------------------------------------
def test_step_table_counts_from_one_with_units_and_plain_numbers():
    result = hybridgait.simulate("paper-fig4", steps=3, trajectory=False)
    lines = text_table(result).splitlines()
    assert [int(line.split()[0]) for line in lines[2:]] == [s.index + 1 for s in result.steps] == [1, 2, 3]
    units = [u for _, u, *_ in STEP_COLUMNS]
    assert all(units) and lines[1].split() == " ".join(units).split()   # a unit under every column
    k = [h for h, *_ in STEP_COLUMNS].index("max |q_e|")
    cells = [line.split()[1 + k] for line in lines[2:]]
    e = [np.degrees(np.max(np.abs(s.output_error))) for s in result.steps]
    assert [float(c) for c in cells] == pytest.approx(e, rel=5e-3)
    assert all("e" not in c for c, v in zip(cells, e) if v > 1e-3)


def test_a_value_that_rounds_to_zero_prints_without_a_sign():
    step = hybridgait.simulate("paper-fig4", steps=1, trajectory=False).steps[0]
    step.min_swing_foot_height = -2e-7                     # -0.0002 mm
    cells = dict(zip((h for h, *_ in STEP_COLUMNS), step_cells(step)))
    assert cells["foot min"] == "0.000"
    step.min_swing_foot_height = -2e-6
    assert dict(zip((h for h, *_ in STEP_COLUMNS), step_cells(step)))["foot min"] == "-0.002"


def test_headline_says_step_or_steps(capsys):
    code, out, _ = cli(capsys, "simulate", "paper-fig4", "--steps", 1)
    assert code == 0 and out.startswith("paper-fig4: completed after 1 step (limits: ideal)\n")
    code, out, _ = cli(capsys, "simulate", "paper-fig4", "--steps", 2)
    assert out.startswith("paper-fig4: completed after 2 steps (limits: ideal)\n")


# -- 7. help, version -----------------------------------------------------------------------
def test_help_pages_have_a_description_and_examples(capsys):
    for command in ["simulate", "animate", "report", "orbit", "reproduce", "robots", "scenarios"]:
        code, out, _ = cli(capsys, command, "--help")
        assert code == 0 and "examples:" in out and f"hybridgait {command}" in out.split("examples:")[1], command
    _, out, _ = cli(capsys, "simulate", "--help")
    assert all(f"{h} ({u}):" in out for h, u, *_ in STEP_COLUMNS)


def test_version_and_the_bare_command(capsys):
    code, out, _ = cli(capsys, "--version")
    assert code == 0 and out.strip() == f"hybridgait {hybridgait.__version__}"
    code, out, err = cli(capsys)
    assert code == 0 and out.startswith("usage: hybridgait") and "examples:" in out and err == ""


# -- 9. random bad values for every scenario key -----------------------------------------------
def all_keys():
    robot = hybridgait.load_scenario("paper-fig4").plant_model()
    keys = [f"{s}.{k}" if s else k for s, checks in SCHEMA.items() for k in checks]
    keys = [k for k in keys if k not in ("name", "description", "reading")]   # free text: nothing is bad
    return keys + [f"{s}.{p}" for s in ROBOT_PARAMETER_SECTIONS for p in robot.parameters]


BAD_LITERALS = ["-1", "0", "-0.5", "1e308", "-1e308", "nan", "inf", "-inf", "1e-320", "true", "'text'", "[]",
                "[1.0, 2.0]", "[[1.0], [2.0, 3.0]]", "{ a = 1 }", "1000000000", "-7", "''", "360.5"]


def schema_refuses(key, literal):
    """Whether the key's own check refuses the value (a value it takes may still fail later)."""
    section, _, name = key.rpartition(".")
    value = hybridgait.scenarios.parse_override(f"{key}={literal}")[1]
    check = SCHEMA[section].get(name) or {"robot": number, "plant.scale": positive}[section]
    try:
        check(key, value)
    except ScenarioError:
        return True
    return False


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(key=st.sampled_from(all_keys()), literal=st.sampled_from(BAD_LITERALS))
def test_bad_values_for_any_key(capsys, tmp_path, key, literal):
    out = tmp_path / f"o-{abs(hash((key, literal)))}"
    code, stdout, err = cli(capsys, "simulate", "paper-fig4", "--steps", 2, "--json", "--set", f"{key}={literal}",
                            "--out", out)
    assert "Traceback" not in err, err
    if code == 0:                           # a value that happens to be valid: a walk, written
        assert not schema_refuses(key, literal) and out.is_dir() and '"outcome"' in stdout
        return
    assert_refused(code, err)
    assert not out.exists() and stdout == ""
    if schema_refuses(key, literal):
        assert key in err


@pytest.mark.parametrize("seconds, said", [(None, "no time measured here yet"),
                                           (0.0, "under 1 s, as measured here before"),
                                           (0.4, "under 1 s, as measured here before"),
                                           (12.4, "about 12 s, as measured here before")])
def test_the_compile_line_names_what_compiles_and_how_long_it_took_here(capsys, seconds, said):
    class Compilation:
        description = "the walk"

        @staticmethod
        def estimate():
            return seconds

    common.say_compiling("start", [Compilation()])
    common.say_compiling("end", [Compilation()])
    assert capsys.readouterr().err == f"hybridgait: compiling the walk for this machine (once; {said})\n"
