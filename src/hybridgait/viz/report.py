"""One self-contained HTML report of a walk: the scenario, the step table, the figures
(embedded as base64 PNG/SVG) and an interactive player of the walk, drawn on a canvas from
the simulated trajectory, with the output errors shown in step with it.

Nothing is fetched: the page's script and style are inlined and the trajectory travels as
JSON inside the file, so it opens offline. The player draws the poses that
``pose.trajectory_poses`` computes (the same geometry as the GIF and the strip).

Step numbers on the page are 1-based: "step k" is the k-th swing phase, which ends with the
k-th impact (``StepRecord.index == k - 1``).
"""

import base64
import html
import io
import json
from importlib import resources

import numpy as np

from ..sim.domains import output_errors
from . import style
from .pose import (ending, footprints, ground_outline, labelled_masses, mass_marker_sizes, swing_phases,
                   trajectory_poses)
from .step_columns import legend, step_cells, step_columns

DEG = 180.0 / np.pi
def _flat(a, digits=4):
    return [round(float(v), digits) for v in np.asarray(a).ravel()]


def _ground(model, result, trajectory, margin=10.0):
    """The ground's world outline under the whole walk, ``margin`` metres beyond each end."""
    return ground_outline(model, result, float(trajectory.stance_x.min()) - margin,
                          float(trajectory.stance_x.max()) + margin)


def player_data(result, model, outputs, friction=None, controlled=None):
    """The JSON the page's player draws: world-frame poses at every trajectory sample, the
    footprints, impact times, output errors (deg; ``outputs``: the virtual constraints of each
    domain, ``Scenario.domain_outputs``; null where a domain does not control one, ``controlled``:
    ``Scenario.controlled_outputs``) and the stance foot's normal force (N) and
    friction ratio ``F_t / F_n`` (null where ``F_n <= 0``), with the floor's ``friction``
    coefficient (null on an ideal floor, and where it is infinite: no cone to draw); ``steps``
    the swing phases shown and ``ending`` what the last frame says of a walk that did not
    complete (``pose.ending``)."""
    from .walk_figures import friction_ratio

    tr = result.trajectory
    p = trajectory_poses(model, tr)
    e = output_errors(tr, outputs, controlled) * DEG

    def or_null(a, digits):     # JSON has neither NaN nor infinity
        return [round(float(v), digits) if np.isfinite(v) else None for v in a]

    return {
        "t": _flat(tr.t, 6),
        "step": [int(k) for k in tr.step],
        "stanceFoot": _flat(p.stance_foot),
        "hip": _flat(p.hip),
        "swingFoot": _flat(p.swing_foot),
        "links": _flat(p.links),
        "linkGroups": list(p.groups),
        "masses": _flat(p.masses),
        "massSizes": [round(float(v) / 1.7, 2) for v in mass_marker_sizes(p.mass_values)],
        "massLabels": {str(k): f"{p.mass_names[k]} {p.mass_values[k]:.3g} kg" for k in labelled_masses(model)},
        "stanceLeg": [int(k) for k in p.stance_leg],
        "footprints": _flat(footprints(model, result)),
        "impactTimes": _flat([s.t_impact for s in result.steps], 6),
        "errors": [or_null(e[:, k], 3) for k in range(e.shape[1])],
        "errorLabels": outputs[0].labels(),
        "normalForce": or_null(tr.force[:, 1], 3),
        "frictionRatio": or_null(friction_ratio(tr.force), 4),
        "friction": float(friction) if friction is not None and np.isfinite(friction) else None,
        "steps": swing_phases(result),
        "ending": ending(result),
        "slopeDeg": round(float(model.slope * DEG), 4),
        "ground": _flat(_ground(model, result, tr)),
        "colors": style.as_dict(),
    }


def _step_table(result):
    columns = step_columns(result)
    heads = [("step", "the step's number, from 1"), ("impact t (s)", "the time of the step's impact")] + [
        (f"{h} ({u})", meaning) for h, u, _, _, meaning in columns]
    head = "".join(f'<th title="{html.escape(m)}">{html.escape(h)}</th>' for h, m in heads)
    rows = "\n".join(f'<tr data-step="{s.index + 1}">'
                     + "".join(f"<td>{html.escape(v)}</td>"
                               for v in [str(s.index + 1), f"{s.t_impact:.3f}", *step_cells(s, columns)])
                     + "</tr>" for s in result.steps)
    return f'<table id="step-table"><thead><tr>{head}</tr></thead><tbody>\n{rows}\n</tbody></table>'


def _step_legend(result):
    lines = legend(step_columns(result))
    return '<ul class="legend" id="step-legend">' + "".join(f"<li>{html.escape(line)}</li>" for line in lines) + "</ul>"


def _scenario_table(scenario):
    rows = []
    for section, values in scenario.data.items():
        for key, value in values.items():
            if value is None or section == "":
                continue
            rows.append(f"<tr><td>{html.escape(section)}.{html.escape(key)}</td>"
                        f"<td>{html.escape(json.dumps(value))}</td></tr>")
    return '<table class="scenario">' + "".join(rows) + "</table>"


def _figure_uri(fig, fmt="png", dpi=110):
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi)
    plt.close(fig)
    mime = "image/svg+xml" if fmt == "svg" else "image/png"
    return f"data:{mime};base64,{base64.b64encode(buf.getvalue()).decode('ascii')}"


def _figures(result, scenario, model):
    from .strip import strip_figure
    from .walk_figures import outputs_figure, phase_portrait_figure, stance_force_figure, step_time_figure

    figs = []
    if result.steps:
        figs.append(("Step time", _figure_uri(step_time_figure(result))))
    if result.trajectory is not None and len(result.trajectory.t):
        controller = scenario.controller()
        if controller.outputs.p or model.m:   # a passive walker without outputs has neither
            figs.append(("Output errors and torques", _figure_uri(outputs_figure(
                result, scenario.domain_outputs(), controlled=scenario.controlled_outputs()))))
        friction = scenario.setting("contact.friction")
        figs.append(("Stance-foot force", _figure_uri(stance_force_figure(result, friction))))
        n = result.trajectory.n
        figs.append((f"Trajectory on (q1, dq1, dq{n})", _figure_uri(phase_portrait_figure(result))))
        last = int(result.trajectory.step.max()) + 1
        first = max(1, last - 1)
        fig, _ = strip_figure(result, model, first, last)
        figs.append((f"Snapshot strip, steps {first}-{last}", _figure_uri(fig, "svg")))
    return "\n".join(f'<figure><img alt="{html.escape(c)}" src="{uri}"><figcaption>{html.escape(c)}</figcaption>'
                     f"</figure>" for c, uri in figs)


def _resource(name):
    return resources.files(__package__).joinpath(name).read_text()


def _script_safe_json(obj):
    return json.dumps(obj, separators=(",", ":")).replace("</", "<\\/")


def report_html(result, scenario, title=None):
    """The report page as a string."""
    model = scenario.plant_model()
    title = title or f"hybridgait: {result.scenario}"
    has_player = result.trajectory is not None and len(result.trajectory.t) > 0
    friction = scenario.setting("contact.friction")
    data = (player_data(result, model, scenario.domain_outputs(), friction, scenario.controlled_outputs())
            if has_player else None)
    description = scenario.data[""].get("description", "")
    reading = scenario.data[""].get("reading", "") or ""
    summary = html.escape(result.headline() + (f" ({result.message})" if result.message else "")
                          + f"; limits: {scenario.limits_label()}")
    page = _resource("report_template.html")
    parts = {
        "TITLE": html.escape(title),
        "STYLE": _resource("report.css"),
        "SCRIPT": _resource("player.js").replace("</", "<\\/") if has_player else "",
        "DATA": _script_safe_json(data),
        "SCENARIO_NAME": html.escape(result.scenario),
        "DESCRIPTION": html.escape(description),
        "READING": html.escape(reading),
        "SOURCE": html.escape(scenario.source),
        "SUMMARY": summary,
        "SCENARIO_TABLE": _scenario_table(scenario),
        "STEP_TABLE": _step_table(result),
        "STEP_LEGEND": _step_legend(result),
        "FIGURES": _figures(result, scenario, model),
        "PLAYER_DISPLAY": "" if has_player else "hidden",
    }
    for key, value in parts.items():
        page = page.replace("{{" + key + "}}", value)
    return page


def write_report(result, scenario, out, title=None):
    """Write the report of ``result`` (a walk of ``scenario``) to ``out``; returns the path."""
    from pathlib import Path

    out = Path(out)
    out.write_text(report_html(result, scenario, title), encoding="utf-8")
    return out
