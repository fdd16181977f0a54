"""Pages generated from the code, so that they cannot drift from it: the command line (from
the argument parsers), the scenario, sweep, design and tuning file formats (from their schemas and
key tables) and a page per module of the API reference. Written into ``docs/reference/`` and
``docs/api/`` when the build starts; after the build, every
command-line option and every file key must appear in the built pages, or the build fails.

The generators are plain functions returning Markdown, so the tests run them without Sphinx.
"""

import argparse
import os
import pkgutil
import re
from html import unescape
from pathlib import Path

import hybridgait
from hybridgait.cli import parser
from hybridgait.control import CONTROLLERS, controller_parameters
from hybridgait.design.spec import DESIGN_DEFAULTS, DESIGN_HELP, DESIGN_SCHEMA
from hybridgait.model import builtin_robots, load_robot
from hybridgait.scenarios.key_help import HELP
from hybridgait.scenarios.profiles import IDEAL, PROFILE_KEYS, REALISTIC
from hybridgait.scenarios.schema import DEFAULTS, SCHEMA
from hybridgait.sweeps.keys import KEYS, TABLES
from hybridgait.metastability import keys as metastability_keys
from hybridgait.tuning import keys as tuning_keys

REFERENCE = "reference"     # the generated pages' folders, under docs/
API = "api"


def _cell(text):
    """A table cell: quoted values as code (``"none"`` stays straight quotes), pipes escaped."""
    text = re.sub(r'(?<!`)"([^"`]*)"(?!`)', r'`"\1"`', str(text))
    return text.replace("|", "\\|").replace("\n", " ")


def _code(value):
    if value is None:
        return '`"none"`'
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, str):
        return f'`"{value}"`'
    return f"`{value!r}`"


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _default(section, key):
    defaults = DEFAULTS.get(section, {})
    return _code(defaults[key]) if key in defaults else ""


# -- the scenario file -----------------------------------------------------------------------------

def scenario_format():
    """The scenario file's reference: every section and key, what it accepts, its default."""
    out = ["# The scenario file\n",
           "A scenario is a TOML file with the sections below; `--set section.key=value` overrides any key on "
           "the command line. Angles are in degrees in files (keys ending in `_deg`) and radians inside the "
           "library. A key that is not listed, a wrong type or a value outside its range is refused with one "
           "line naming the key (exit code 2). This page is generated from `hybridgait.scenarios.schema` and "
           "`hybridgait.scenarios.key_help`.\n"]
    parameters = controller_parameters()
    for section, checks in SCHEMA.items():
        title = f"[{section}]" if section else "Top level"
        out.append(f"## {title}\n")
        if section == "plant.scale":
            out.append("Multipliers of the robot's parameters for the plant, the true robot (the controller "
                       "keeps the nominal ones): any parameter of the chosen robot, a number > 0.\n")
        rows = [(f"`{key}`", check.rule, _default(section, key), HELP[section][key])
                for key, check in checks.items() if section != "controller" or key not in parameters]
        if rows:
            out.append(_table(("key", "accepts", "default", "meaning"), rows))
        if section == "robot":
            out.append("\nAnd any parameter of the chosen robot (a number): the built-in robots' are\n")
            out.append(_table(("robot", "parameters (defaults)"), [
                (f"`{name}`", ", ".join(f"`{k}` = {v:g}" for k, v in load_robot(name).parameters.items()))
                for name in builtin_robots()]))
        if section == "controller":
            used = {k: [kind for kind, cls in CONTROLLERS.items() if k in cls.PARAMETERS] for k in parameters}
            out.append("\nThe controllers' parameters (each kind reads its own):\n")
            out.append(_table(("key", "accepts", "default", "meaning", "used by"), [
                (f"`{k}`", checks[k].rule, _default(section, k), spec.doc, ", ".join(f"`{u}`" for u in used[k]))
                for k, spec in parameters.items()]))
        if section == "limits":
            out.append("\nWhat each profile sets (a key given explicitly overrides it; the realistic torque and "
                       "rate limits are RABBIT's scaled to the robot's mass and leg length, see "
                       "`hybridgait.scenarios.profiles`):\n")
            out.append(_table(("key", "ideal", "realistic"), [
                (f"`{s}.{k}`", _code(IDEAL[(s, k)]),
                 _code(REALISTIC[(s, k)]) if (s, k) in REALISTIC else "scaled from RABBIT's")
                for s, k in PROFILE_KEYS]))
        out.append("")
    return "\n".join(out)


# -- the sweep file --------------------------------------------------------------------------------

def table_title(table, arrays):
    """``Top level``, ``[table]`` or, for an array of tables, ``[[table]]``."""
    return "Top level" if not table else (f"[[{table}]]" if table in arrays else f"[{table}]")


def _keys_format(heading, tables, keys, arrays):
    """A file whose tables and keys are declared as ``TABLES`` and ``KEYS`` (sweeps, tuning)."""
    out = [heading]
    for table, entries in keys.items():
        out.append(f"## {table_title(table, arrays)}\n\n{tables[table][0].upper()}{tables[table][1:]}.\n")
        if entries:
            out.append(_table(("key", "meaning"), [(f"`{k}`", v) for k, v in entries.items()]))
    return "\n".join(out)


SWEEP_ARRAYS = ("axis", "random.axis")
TUNE_ARRAYS = ("parameter",)


def sweep_format():
    return _keys_format("# The sweep file\n\nA sweep file (TOML) names a base scenario and axes over its keys; "
                        "each walker is one sample. Any key outside these tables is refused. Generated from "
                        "`hybridgait.sweeps.keys`; how the samples are made and stored: "
                        "[Sweeps and basins](../sweeps.md).\n", TABLES, KEYS, SWEEP_ARRAYS)


def tune_format():
    return _keys_format("# The tuning file\n\nA tuning file (TOML) names a base scenario, the keys to tune within "
                        "ranges and the objective; `hybridgait tune` searches them by CMA-ES. Any key outside these "
                        "tables is refused. Generated from `hybridgait.tuning.keys`; the method: "
                        "[Tuning controllers](../design.md).\n", tuning_keys.TABLES, tuning_keys.KEYS, TUNE_ARRAYS)


def metastability_format():
    return _keys_format("# The metastability file\n\nA metastability file (TOML) names a walker, its rough ground "
                        "at several roughness values, and how Monte Carlo and the Markov chain measure its mean "
                        "first-passage time; `hybridgait metastability` runs it. Any key outside these tables is "
                        "refused. Generated from `hybridgait.metastability.keys`; the method: "
                        "[Metastability](../metastability.md).\n", metastability_keys.TABLES, metastability_keys.KEYS,
                        ())


# -- the design file -------------------------------------------------------------------------------

def design_format():
    out = ["# The design file\n",
           "A design file is a scenario file (the first guess: Bezier outputs and "
           "`initial.zero_dynamics_dtheta`) plus a `[design]` section, whose keys are below. Generated from "
           "`hybridgait.design.spec`; the method: [Designing gaits](../design.md).\n",
           "## [design]\n",
           _table(("key", "accepts", "default", "meaning"), [
               (f"`{k}`", check.rule, _code(DESIGN_DEFAULTS[k]) if k in DESIGN_DEFAULTS else "", DESIGN_HELP[k])
               for k, check in DESIGN_SCHEMA.items()])]
    return "\n".join(out)


# -- the command line ------------------------------------------------------------------------------

def _subcommands(p):
    for action in p._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def _help(p, width=100):
    """``p``'s ``--help`` text at a fixed width (argparse reads it from ``COLUMNS``)."""
    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(width)
    try:
        return p.format_help()
    finally:
        if saved is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = saved


def cli_page():
    """Every command's ``--help``, verbatim. (sphinx-argparse was tried: it reads the help texts
    as reStructuredText, and ours, written for a terminal, are not: ``|q_e|`` is a substitution
    there, an aligned list of examples an indentation error.)"""
    p = parser()
    out = ["# The command line\n",
           "`hybridgait COMMAND [options]`; `hybridgait COMMAND --help` prints the same text as below. Every "
           "command checks its arguments before any work: bad input is refused with one line on stderr naming "
           "the problem and exit code 2, and nothing is written. A walker that falls is an outcome, printed "
           "like any other (exit code 0). Ctrl-C stops any command within a second (exit code 130), keeping "
           "what was finished. This page is generated from the argument parsers.\n",
           "## hybridgait\n", f"```text\n{_help(p)}```\n"]
    for name, sub in _subcommands(p).items():
        out += [f"## hybridgait {name}\n", f"```text\n{_help(sub)}```\n"]
    return "\n".join(out)


def command_options():
    """``{command: [option strings and positional names]}`` of every command, "" the program's own."""
    p = parser()
    commands = {"": p, **_subcommands(p)}
    return {name: [s for a in sub._actions for s in (a.option_strings or [a.dest]) if a.dest != "help"
                   and not isinstance(a, argparse._SubParsersAction)]
            for name, sub in commands.items()}


# -- the API reference -----------------------------------------------------------------------------

def public_modules():
    """Every module of the package but the private ones (``_cache``, ``__main__``) and the command
    line's own (``cli.*``: the command line is documented on its page, from its parsers), in order."""
    found = [m.name for m in pkgutil.walk_packages(hybridgait.__path__, "hybridgait.")]
    return ["hybridgait"] + sorted(n for n in found if not any(p.startswith("_") for p in n.split("."))
                                   and not n.startswith("hybridgait.cli."))


def api_page(module):
    """One module's page. Written out, not by autosummary, which resolves a dotted name through
    the packages' attributes, and there ``hybridgait.simulate`` is the function, not the module."""
    return f"{module}\n{'=' * len(module)}\n\n.. automodule:: {module}\n"


PAGES = {"cli.md": cli_page, "scenario-file.md": scenario_format, "sweep-file.md": sweep_format,
         "design-file.md": design_format, "tuning-file.md": tune_format,
         "metastability-file.md": metastability_format}


def _write(path, text):
    path.parent.mkdir(exist_ok=True)
    if not path.is_file() or path.read_text() != text:   # an unchanged page keeps its build
        path.write_text(text)


def write_pages(app):
    for name, make in PAGES.items():
        _write(Path(app.srcdir) / REFERENCE / name, make())
    for module in public_modules():
        _write(Path(app.srcdir) / API / f"{module}.rst", api_page(module))


def _page_text(outdir, page):
    html = (Path(outdir) / page).read_text()
    return unescape(re.sub(r"<[^>]+>", " ", html))


def _on(name, text):
    """``name`` appears in ``text`` as a whole word (``--out`` is not ``--output``)."""
    return re.search(rf"(?<![\w-]){re.escape(name)}(?![\w-])", text) is not None


def missing_from_build(outdir):
    """What the built pages lack: every option of every command must be on ``cli.html``, every
    scenario key and controller parameter on the scenario file's page, every sweep or tuning
    key on its file's page."""
    missing = []
    cli = _page_text(outdir, f"{REFERENCE}/cli.html")
    for command, options in command_options().items():
        missing += [f"cli: hybridgait {command} {o}" for o in options if not _on(o, cli)]
    scenario = _page_text(outdir, f"{REFERENCE}/scenario-file.html")
    keys = [k for checks in SCHEMA.values() for k in checks] + list(controller_parameters())
    missing += [f"scenario file: {k}" for k in keys if not _on(k, scenario)]
    sweep = _page_text(outdir, f"{REFERENCE}/sweep-file.html")
    missing += [f"sweep file: {k}" for keys in KEYS.values() for k in keys if not _on(k, sweep)]
    tune = _page_text(outdir, f"{REFERENCE}/tuning-file.html")
    missing += [f"tuning file: {k}" for keys in tuning_keys.KEYS.values() for k in keys if not _on(k, tune)]
    rough = _page_text(outdir, f"{REFERENCE}/metastability-file.html")
    missing += [f"metastability file: {k}" for keys in metastability_keys.KEYS.values() for k in keys
                if not _on(k, rough)]
    return missing


def check_build(app, exception):
    if exception is not None or app.builder.name != "html":
        return
    missing = missing_from_build(app.outdir)
    if missing:
        from sphinx.errors import ExtensionError
        raise ExtensionError("the built pages lack: " + "; ".join(missing))


def setup(app):
    app.connect("builder-inited", write_pages)
    app.connect("build-finished", check_build)
    return {"parallel_read_safe": True, "version": "1"}
