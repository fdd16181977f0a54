"""The documentation's generated pages: every scenario, sweep and design key and every
command-line option is on them, with what it means; the key tables the pages come from hold
exactly the keys the files accept. (The site's build runs the same check on the built HTML.)"""

import re
import sys
from pathlib import Path

import pytest

from hybridgait.control import controller_parameters
from hybridgait.design.spec import DESIGN_HELP, DESIGN_SCHEMA
from hybridgait.scenarios.key_help import HELP
from hybridgait.scenarios.schema import SCHEMA
from hybridgait.sweeps import SweepError, parse_sweep
from hybridgait.sweeps.keys import KEYS, TABLES
from hybridgait.tuning import keys as tuning_keys
from hybridgait.tuning.spec import TuneError, load_tune

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "_ext"))
import generated_pages as pages  # noqa: E402


def _section(page, title):
    """The text of a generated page under the heading ``## title``, up to the next one."""
    return page.split(f"\n## {title}\n")[1].split("\n## ")[0]


def _row_of(page, key):
    """The table row of ``key`` on a generated page (its first cell is the key in backticks)."""
    rows = [line for line in page.splitlines() if line.startswith(f"| `{key}` |")]
    assert rows, f"{key} has no row"
    return rows[0]


def _lists_every_key(page, keys, tables, arrays=()):
    """Every table of a file's key tables on its generated page, with what it is for, and each of
    its keys in a row with its meaning."""
    for table, meanings in keys.items():
        text = _section(page, pages.table_title(table, arrays))
        assert tables[table][1:] in text
        for key, meaning in meanings.items():
            assert meaning and pages._cell(meaning) in _row_of(text, key)


def _refuses_unknown_keys(load, error, path, cases):
    """``load`` refuses each ``(where, text)`` of ``cases`` (written to ``path``), naming ``where``."""
    for where, text in cases:
        path.write_text(text)
        with pytest.raises(error, match=re.escape(where)):
            load(path)


def test_every_scenario_key_has_a_meaning_and_a_rule():
    parameters = controller_parameters()
    for section, checks in SCHEMA.items():
        own = {k for k in checks if section != "controller" or k not in parameters}
        assert set(HELP[section]) == own, section
        for key, check in checks.items():
            assert isinstance(check.rule, str) and check.rule, f"{section}.{key}"
    assert set(HELP) == set(SCHEMA)
    assert all(spec.doc for spec in parameters.values())
    assert all(text for section in HELP.values() for text in section.values())


def test_the_scenario_page_lists_every_key_with_its_rule_default_and_meaning():
    page = pages.scenario_format()
    for section, checks in SCHEMA.items():
        text = _section(page, f"[{section}]" if section else "Top level")
        for key, check in checks.items():
            assert pages._cell(check.rule) in _row_of(text, key)
    pid = _row_of(page, "kp")
    assert "1500.0" in pid and "`geometric-pid`" in pid and "finite-time" not in pid
    assert "`geometric-pid`" not in _row_of(page, "alpha")
    assert "`m_torso` = 12" in page                      # the built-in robots' parameters
    assert "`contact.friction` | `\"none\"` | `0.6`" in page   # the profiles' values


def test_the_sweep_keys_are_exactly_what_a_sweep_file_accepts():
    _lists_every_key(pages.sweep_format(), KEYS, TABLES, pages.SWEEP_ARRAYS)
    base = {"scenario": "paper-fig4", "steps": 2, "axis": [{"key": "terrain.slope_deg", "values": [20.0]}]}
    parse_sweep(base)
    for table, extra in [("", {"colour": 1}), ("axis", None), ("convergence", {"tolerance": 1e-3, "colour": 1}),
                         ("basin", {"colour": 1}), ("maps", {"colour": "x"})]:
        data = dict(base)
        if table == "":
            data.update(extra)
        elif table == "axis":
            data["axis"] = [{"key": "terrain.slope_deg", "values": [20.0], "colour": 1}]
        else:
            data[table] = extra
        with pytest.raises(SweepError, match="colour"):
            parse_sweep(data)


def test_the_tuning_keys_are_exactly_what_a_tuning_file_accepts(tmp_path):
    _lists_every_key(pages.tune_format(), tuning_keys.KEYS, tuning_keys.TABLES, pages.TUNE_ARRAYS)
    base = ('scenario = "grizzle2001"\nsteps = 2\n[objective]\nstart = 0.0\nstop = 1.0\nstep = 1.0\n'
            '[[parameter]]\nkey = "controller.kp"\nlow = 100.0\nhigh = 5000.0\n[cma]\npopulation = 2\n')
    (tmp_path / "ok.toml").write_text(base)
    load_tune(tmp_path / "ok.toml")
    _refuses_unknown_keys(load_tune, TuneError, tmp_path / "bad.toml", [
        ("colour", "colour = 1\n" + base), ("objective.colour", base.replace("step = 1.0", "step = 1.0\ncolour = 1")),
        ("parameter[0].colour", base.replace("high = 5000.0", "high = 5000.0\ncolour = 1")),
        ("cma.colour", base + "colour = 1\n")])


def test_the_design_page_lists_every_design_key():
    assert set(DESIGN_HELP) == set(DESIGN_SCHEMA)
    page = pages.design_format()
    for key, check in DESIGN_SCHEMA.items():
        assert pages._cell(check.rule) in _row_of(page, key)


def test_the_command_line_page_has_every_command_and_option():
    page = pages.cli_page()
    options = pages.command_options()
    assert {"simulate", "orbit", "design", "tune", "sweep", "animate", "report"} <= set(options)
    for command, names in options.items():
        section = _section(page, f"hybridgait {command}".strip())
        for name in names:
            assert re.search(rf"(?<![\w-]){re.escape(name)}(?![\w-])", section), f"{command} {name}"
    assert "--strip-steps" in options["animate"] and "--dask-timeout" in options["sweep"]


def test_the_metastability_keys_are_exactly_what_a_metastability_file_accepts(tmp_path):
    from hybridgait.metastability import keys as rough_keys
    from hybridgait.metastability.spec import MetastabilityError, load_metastability

    _lists_every_key(pages.metastability_format(), rough_keys.KEYS, rough_keys.TABLES)
    base = ('scenario = "rimless-wheel"\n[set]\n"simulation.steps" = 5\n[terrain]\nframe = "base"\nvary = "slope"\n'
            'distribution = "normal"\nmean_deg = -8.0\nroughness_deg = [1.0]\n[monte_carlo]\nwalkers = 2\n'
            'max_steps = 2\nseed = 1\nconfidence = 0.9\n[markov]\nsamples = 3\nspan = 4.0\nradius = 0.5\n'
            'max_points = 10\nvariance = 0.99\n')
    (tmp_path / "ok.toml").write_text('name = "ok"\ndescription = "d"\n' + base)
    load_metastability(tmp_path / "ok.toml")
    _refuses_unknown_keys(load_metastability, MetastabilityError, tmp_path / "bad.toml", [
        ("colour", "colour = 1\n" + base), ("terrain.colour", base.replace("frame", "colour = 1\nframe")),
        ("monte_carlo.colour", base.replace("walkers", "colour = 1\nwalkers")),
        ("markov.colour", base + "colour = 1\n")])
