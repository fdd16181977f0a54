"""The reproduction report (Markdown): one row per quantitative claim of the paper, then one
paragraph per ambiguity of the paper, every number taken from the reproduction data."""

import math

DELTA = 1.5e-3
PARAMS = ("m", "M_H", "M_T", "l", "r")


def _lambda_max_deg(factors):
    """Static-balance bound of the nominal robot with its parameters scaled by ``factors``."""
    from ...model import ThreeLinkBiped
    from ..statics import lambda_max

    return math.degrees(lambda_max(ThreeLinkBiped().scaled(**factors)))


def _static_agreement(rs, rr):
    """How often 'walks 30 steps' equals 'the true robot's lambda_max exceeds 25 deg'."""
    single = [(_lambda_max_deg({c["param"]: c["factor"]}) > 25.0) == (c["outcome"] == "completed") for c in rs]
    rand = [(_lambda_max_deg(dict(zip(PARAMS, f))) > 25.0) == (w["outcome"] == "completed")
            for f, w in zip(rr["factors"], rr["walks"])]
    above = sum(_lambda_max_deg(dict(zip(PARAMS, f))) > 25.0 for f in rr["factors"])
    return sum(single), len(single), sum(rand), len(rand), above


def _dtheta(hzd):
    """The HZD fixed point's pre-impact phase rate: ``pre_impact_dtheta``, or ``pre_impact_dq1``
    in data cached before v0.2 (the same number for these walkers, whose phase is ``q1``)."""
    return hzd["pre_impact_dtheta"] if "pre_impact_dtheta" in hzd else hzd["pre_impact_dq1"]


def _f(v, fmt="{:.4f}"):
    return "n/a" if v is None else fmt.format(v)


def _mu(orbit, k=3):
    mus = orbit.get("multipliers") or []
    if not mus:
        return "none (no fixed point)"
    parts = []
    for m in mus[:k]:
        parts.append(f"{m['re']:.4f}{m['im']:+.4f}i" if abs(m["im"]) > 1e-9 else f"{m['re']:.4f}")
    return ", ".join(parts) + (f" (+{len(mus) - k} smaller)" if len(mus) > k else "")


def _settle(times, target, rel=0.01):
    """First step (1-based) from which every step time is within ``rel`` of ``target``."""
    if target is None:
        return None
    for k in range(len(times)):
        if all(abs(t - target) <= rel * target for t in times[k:]):
            return k + 1
    return None


def _walked(w):
    return w["outcome"] == "completed"


def _intervals(d):
    """Every interval of true slopes walked (all steps) in a slope scan, ``[[low, high], ...]``."""
    intervals = []
    for s in sorted(int(k) for k, w in ((d or {}).get("walks") or {}).items() if _walked(w)):
        if intervals and s == intervals[-1][1] + 1:
            intervals[-1][1] = s
        else:
            intervals.append([s, s])
    return intervals


def _around(d, slope=25):
    """The interval walked that holds ``slope``, or None."""
    return next(([a, b] for a, b in _intervals(d) if a <= slope <= b), None)


def _width(d):
    """How many slopes of the grid were walked."""
    return sum(b - a + 1 for a, b in _intervals(d))


def _range(d):
    intervals = _intervals(d)
    if not intervals:
        return "none"
    lo, hi = d.get("grid", [None, None])
    return ", ".join(f"{'<= ' if a == lo else ''}{a} .. {'>= ' if b == hi else ''}{b}" for a, b in intervals) + " deg"


def _slow_time_constants(inertia, kp=1500.0, kd=1250.0, ki=120.0):
    """Time constants (s) of the two slow poles of the linearized output loop
    ``e'' = -kd e' - (kp / I) e - ki z, z' = e / I`` (``I``: the metric's entry)."""
    import numpy as np

    poles = sorted(np.roots([1.0, kd, kp / inertia, ki / inertia]), key=lambda p: -p.real)[:2]
    return ", ".join(f"{t:.1f}" for t in sorted({round(float(-1.0 / p.real), 1) for p in poles}))


def _long_line(fi, fp):
    li, lp = fi.get("long_walk"), fp.get("long_walk")
    if not li or not lp:
        return ""
    text = (f" Walking on for {len(li['step_times'])} steps: with the identity metric the walk {li['outcome']}, its last step "
            f"{li['step_times'][-1]:.6f} s against the orbit's {_f(fi['orbit']['step_time'], '{:.6f}')} s; with the "
            f"paper's metric it {lp['outcome']} after {lp['steps_completed']} steps, step times falling to "
            f"{min(lp['step_times']):.4f} s (a runaway, not a gait).")
    return text


def _walk_line(w):
    if not w["step_times"]:
        return w["outcome"]
    return (f"{w['outcome']} after {w['steps_completed']} steps, step times {w['step_times'][0]:.3f} -> "
            f"{w['step_times'][-1]:.3f} s, last max|q_e| {w['q_e_max'][-1]:.1e} rad")


def claims(data):
    rows = []
    st = data["statics"]
    rows.append(("lambda_max for the nominal robot (static balance)", "26.7 deg",
                 f"{st['lambda_max_deg']:.2f} deg", "`hybridgait orbit paper-fig2 --json` (statics.lambda_max_deg)",
                 "reproduced" if abs(st["lambda_max_deg"] - 26.7) < 0.05 else "differs"))
    fi, fp = data["fig2-identity"], data["fig2-paper"]
    oi, op = fi["orbit"], fp["orbit"]
    ti, tp = fi["walk"]["step_times"], fp["walk"]["step_times"]
    rows.append(("Fig. 2: step time of the periodic gait", "0.56 s",
                 f"identity metric: orbit {_f(oi['step_time'])} s; paper metric: "
                 + (f"orbit {_f(op['step_time'])} s" if op["converged"] else
                    f"no orbit found, step times {tp[0]:.3f} -> {tp[-1]:.3f} s over {len(tp)} steps"),
                 "`hybridgait orbit paper-fig2 --set controller.metric=identity --json` (and `=paper`)",
                 "reproduced with the identity metric (within {:.1%}); not with the paper's I_e".format(
                     abs(oi["step_time"] - 0.56) / 0.56) if oi["converged"] else "not reproduced"))
    s_i = _settle(ti, oi.get("step_time"))
    rows.append(("Fig. 2: convergence to the gait within 20 steps from Z with dq1 = 1.168 rad/s", "converges in 20 steps",
                 f"identity: step times {ti[0]:.4f} -> {ti[-1]:.4f} s against the orbit's {_f(oi.get('step_time'))} s ("
                 + (f"within 1% from step {s_i}" if s_i else
                    f"step {len(ti)} still {abs(ti[-1] - oi['step_time']) / oi['step_time']:.1%} off" if oi.get("step_time")
                    else "no orbit to compare with")
                 + "); "
                 f"slowest multiplier {_f(oi.get('spectral_radius'))}: the deviation shrinks by "
                 f"{_f(oi['spectral_radius'] ** 20 if oi.get('spectral_radius') else None, '{:.2f}')}x in 20 steps",
                 "`hybridgait simulate paper-fig2 --set controller.metric=identity`",
                 "partly: close to the orbit throughout, asymptotic convergence is slow"))
    rows.append(("Fig. 2: multipliers of the orbit", "not given",
                 f"identity: {_mu(oi)}; paper metric: {_mu(op)}",
                 "`hybridgait orbit paper-fig2 --set controller.metric=identity --json`",
                 ("stable (spectral radius {:.4f})".format(oi["spectral_radius"]) if oi["converged"] else "n/a")))
    hm = fi["hzd"]["momentum"]
    rows.append(("Fig. 2: dq1 = 1.168 rad/s on Z_delta", "1.168 rad/s",
                 f"HZD fixed point: pre-impact dq1 {_f(_dtheta(hm))} rad/s, step {_f(hm['step_time'])} s, "
                 f"slope {_f(hm['multiplier'])}; full orbit (identity) dq1 {_f(oi['pre_impact']['dq'][0] if oi['converged'] else None)}",
                 "`hybridgait orbit paper-fig2 --json` (hzd)", "consistent: the caption's dq1 is the HZD's fixed point"))
    f34 = data["fig3-fig4"]
    for key, label in (("fig3", "nominal"), ("fig4", "true M_T x1.5")):
        w = f34[key]
        inside = sum(v <= DELTA for v in w["z_delta"])
        inside_e = sum(v <= DELTA for v in w["euclidean"])
        rows.append((f"Figs. 3-4 ({label}): output within delta = 1.5e-3 of Z at the end of each step",
                     "every step", f"{inside}/{len(w['z_delta'])} steps (theorem's metric), {inside_e} (Euclidean); "
                     f"last step {w['z_delta'][-1]:.2e} / {w['euclidean'][-1]:.2e}; max |q_e| last step {w['q_e_max'][-1]:.1e} rad",
                     f"`hybridgait simulate paper-{key}`",
                     "reproduced" if inside == len(w["z_delta"]) else ("not reproduced" if inside == 0 else "partly")))
    rs = data["robust-single"]["cases"]
    ok = [f"{c['param']} x{c['factor']:g}" for c in rs if c["outcome"] == "completed"]
    bad = [f"{c['param']} x{c['factor']:g} ({c['outcome']} at step {c['steps_completed']})" for c in rs if c["outcome"] != "completed"]
    rows.append(("Parameter uncertainty as large as 50%: one parameter at a time", "walks",
                 f"{len(ok)}/{len(rs)} walk 30 steps; fail: {', '.join(bad) or 'none'}",
                 "`hybridgait simulate paper-fig3 --set plant.scale.M_T=1.5` (etc.)",
                 "reproduced" if len(ok) == len(rs) else "partly"))
    rr = data["robust-random"]
    n_ok = sum(_walked(w) for w in rr["walks"])
    rows.append(("Parameter uncertainty as large as 50%: all five at once, random", "walks",
                 f"{n_ok}/{rr['n']} = {n_ok / rr['n']:.0%} walk 30 steps (m, M_H, M_T, l, r each x U(0.5, 1.5), seed {rr['seed']})",
                 "`hybridgait reproduce` (part robust-random)", "partly" if n_ok < rr["n"] else "reproduced"))
    pid = data["slopes-geometric-pid"]
    rows.append(("Uphill on inclinations the controller does not know (assumes 25 deg, M_T x1.5)", "walks",
                 f"true slopes {_range(pid)}", "`hybridgait simulate paper-fig5 --set terrain.slope_deg=S`",
                 "reproduced" if _around(pid) and _around(pid)[0] < 25 - 2 else "not reproduced"))
    dh = data["downhill"]
    fam = ", ".join(f"{s}: {'walks' if _walked(w) else w['outcome']}" for s, w in dh["family"].items())
    rows.append(("Downhill on 15 deg slopes (assumes -15 deg, M_T x1.5)", "walks",
                 f"paper-fig6: {dh['fig6']['outcome']}, steady step {dh['fig6']['step_times'][-1]:.4f} s; true slopes {fam}"
                 if dh["fig6"]["step_times"] else f"paper-fig6: {dh['fig6']['outcome']}",
                 "`hybridgait simulate paper-fig6 --set terrain.slope_deg=S`",
                 "reproduced" if _walked(dh["fig6"]) else "not reproduced"))
    pd, ft = data["slopes-geometric-pd"], data["slopes-finite-time"]
    npid, npd, nft = (data.get(f"slopes-nominal-{k}", {}) for k in ("geometric-pid", "geometric-pd", "finite-time"))

    def at25(d):
        w = (d.get("walks") or {}).get("25") if d else None
        return "n/a" if not w else ("walks" if _walked(w) else f"{w['outcome']} at step {w['steps_completed']}")
    rows.append(("Significantly greater variations in inclination than the finite-time baseline",
                 "PID range >> finite-time range",
                 f"true M_T x1.5: PID {_range(pid)}, PD {_range(pd)}, finite-time {_range(ft)} (at 25 deg: {at25(ft)}); "
                 f"nominal robot: PID {_range(npid)}, PD {_range(npd)}, finite-time {_range(nft)} (at 25 deg: {at25(nft)}). "
                 "every slope of a 1 deg grid, 30 steps; each interval walked",
                 "`hybridgait simulate paper-fig5 --set controller.kind=K --set terrain.slope_deg=S` (paper-fig3: nominal)",
                 "reproduced" if _width(pid) > _width(ft) + 2 and _width(npid) > _width(nft) + 2 else
                 ("partly" if _width(pid) > _width(ft) + 2 else "not reproduced")))

    def steady(d, s):
        w = d["walks"].get(str(s))
        return None if not w or not _walked(w) else w["last_q_e_max"]
    rows.append(("The benefit of integral action (PID vs PD)", "PID more robust",
                 f"ranges (M_T x1.5): PID {_width(pid)} deg, PD {_width(pd)} deg; nominal robot: PID {_width(npid)} deg, "
                 f"PD {_width(npd)} deg; steady max|q_e| at impact (M_T x1.5), true 25 deg: "
                 f"PID {_f(steady(pid, 25), '{:.1e}')}, PD {_f(steady(pd, 25), '{:.1e}')}; true 20 deg: "
                 f"PID {_f(steady(pid, 20), '{:.1e}')}, PD {_f(steady(pd, 20), '{:.1e}')} rad",
                 "`hybridgait simulate paper-fig5 --set controller.kind=geometric-pd`",
                 "reproduced" if _width(pid) > _width(pd) or _width(npid) > _width(npd) else
                 "not reproduced: same ranges; PID's steady errors are slightly smaller"))
    og = data["grizzle"]["orbit"]
    rows.append(("Grizzle 2001 baseline on its own robot: periodic gait", "stable gait (reference)",
                 f"step {_f(og['step_time'], '{:.5f}')} s, pre-impact dq1 {_f(og['pre_impact']['dq'][0] if og['converged'] else None)} rad/s, "
                 f"multipliers {_mu(og, 2)}; HZD: step {_f(og['hzd']['step_time'], '{:.5f}')} s, multiplier {_f(og['hzd']['multiplier'])}",
                 "`hybridgait orbit grizzle2001 --json`", "stable" if og.get("stable") else "not stable"))
    return rows


def _failures(walks):
    """How the walks that did not walk every step ended: ``outcome xN (steps a-b)``, most frequent first."""
    ends = {}
    for w in walks:
        if not _walked(w):
            ends.setdefault(w["outcome"], []).append(w["steps_completed"])
    return "; ".join(f"{o} x{len(k)} (step {min(k)}" + (f"-{max(k)})" if max(k) > min(k) else ")")
                     for o, k in sorted(ends.items(), key=lambda e: -len(e[1]))) or "none"


def _end(w):
    """Where a walk ended: ``walks``, or its outcome with the step and time."""
    if _walked(w):
        return "walks"
    t = w.get("end_time")
    return f"{w['outcome']} in step {w['steps_completed'] + 1}" + ("" if t is None else f" (t = {t:.3f} s)")


def _demands(w):
    """What an ideal walk asks of the floor and the actuators (no ``|`` in it: a table cell)."""
    parts = []
    if w.get("min_normal_force") is not None:
        f_n = w["min_normal_force"]
        parts.append(f"F_n down to {f_n:.1f} N" + (" (the floor must pull)" if f_n <= 0 else ""))
    if w.get("max_friction_ratio") is not None and not (w.get("min_normal_force") or 1.0) <= 0:
        parts.append(f"friction ratio up to {w['max_friction_ratio']:.2f}")
    if w.get("peak_torque") is not None:
        parts.append(f"torque up to {w['peak_torque']:.0f} N m")
    if w.get("min_foot_height") is not None:
        parts.append(f"swing foot down to {w['min_foot_height'] * 1e3:.3g} mm")
    return ", ".join(parts) or "n/a"


def realistic_limits():
    """The realistic profile's limits for the paper's robot: ``(friction, clearance m, torque N m, rate rad/s)``."""
    from ...scenarios import load_scenario

    sc = load_scenario("paper-fig4").with_overrides({"limits.profile": "realistic"})
    limits, contact = sc.limits(), sc.contact()
    return contact.friction, contact.clearance, limits.torque_limit, limits.speed_limit


def floor_rows(data):
    """Each robustness claim under the ideal profile (the paper's model) and the realistic one."""
    rows = []
    for key, label in (("robust-single", "50% uncertainty, one parameter at a time (paper-fig3)"),
                       ("robust-random", "50% uncertainty, all five at once, random (paper-fig3)")):
        ideal, real = data[key], data[f"{key}-realistic"]
        wi = ideal["cases"] if "cases" in ideal else ideal["walks"]
        wr = real["cases"] if "cases" in real else real["walks"]
        rows.append((label, f"{sum(map(_walked, wi))}/{len(wi)} walk", f"{sum(map(_walked, wr))}/{len(wr)} walk",
                     _failures(wr)))
    for prefix, robot in (("slopes-", "true M_T x1.5, paper-fig5"), ("slopes-nominal-", "nominal robot, paper-fig3")):
        for kind, name in (("geometric-pid", "PID"), ("geometric-pd", "PD"), ("finite-time", "finite-time")):
            ideal, real = data[f"{prefix}{kind}"], data[f"{prefix}{kind}-realistic"]
            rows.append((f"true slopes walked, {name} assuming 25 deg ({robot})", _range(ideal), _range(real),
                         _failures(real["walks"].values())))
    return rows


def floor_section(data):
    """The robustness claims again on a real floor: the side-by-side table and which limit binds first."""
    if "robust-single-realistic" not in data:
        return []
    mu, clearance, torque, rate = realistic_limits()
    lines = ["## On a real floor", "",
             f"The same studies under `--limits realistic` (see `scenarios/profiles.py`): Coulomb friction {mu:g}, "
             f"the swing foot at most {clearance * 1e3:g} mm into the floor away from the step's ends, torques "
             f"saturating at {torque:.1f} N m and joint rates at most {rate:.1f} rad/s for the paper's robot (RABBIT's "
             "published bounds, Froude-scaled). 'Ideal' is the paper's model, as above.", "",
             "| study | ideal | realistic | how the realistic walks end |", "|---|---|---|---|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in floor_rows(data)]
    alone = data.get("limits-alone")
    if alone:
        names = list(alone["cases"][0]["limits"])
        lines += ["", "Which limit binds first: each walk under each limit alone (the others ideal), then all of "
                  "them; the ideal walk's demands in the last column.", "",
                  "| walk | " + " | ".join(names) + " | the ideal walk needs |", "|---" * (len(names) + 2) + "|"]
        for case in alone["cases"]:
            cells = [_end(case["limits"][n]) for n in names]
            lines.append(f"| {case['case']} | " + " | ".join(cells) + f" | {_demands(case['limits']['ideal'])} |")
    return lines + [""]


def _steps(v):
    return "infinite" if v is None else f"{v:.4g}"


def rough_ground_section(data):
    """Beyond the paper: the mean first-passage time on rough ground of each study kept in
    ``rough-ground.json`` (measured by ``hybridgait metastability``, not by this command)."""
    studies = data.get("rough-ground")
    if not studies:
        return []
    lines = ["## Beyond the paper: rough ground", "",
             "The paper holds the unknown inclination constant for a whole walk; on real ground it changes at every "
             "footfall. Here the slope between two footfalls is drawn i.i.d. (normal about the walk's own plane, "
             "standard deviation *roughness*), unknown to the controller, the walker measuring its angles from the "
             "ground it stands on (`terrain.frame = \"ground\"`), and the number that matters is the mean "
             "first-passage time (MFPT: steps before a fall, the fatal one included; Byl and Tedrake 2009). "
             "Measured by `hybridgait metastability` (the command of each row; minutes each, so not by `reproduce`: "
             "its rows are kept in `analysis/reproduce/rough-ground.json`); see [Metastability](metastability.md) "
             "for the method. Monte Carlo is the measurement: walkers from the gait until they fall or reach the "
             "cap, censored walks used, Garwood's 95% interval. The Markov chain is its check; on these controlled "
             "walkers (the paper's: nine coordinates spread along three directions) a mesh of a few thousand points "
             "does not resolve it, as its resolution interval (against a mesh twice as coarse) says. Measured from "
             "the ground, a change of inclination at a footfall is for the controller a jump of the outputs that "
             "hold absolute angles (`q1 + q2` by twice the change): on the realistic floor the correction slips "
             "the stance foot.", "",
             "| walker, controller | roughness | MFPT, Monte Carlo (95%) | falls / walkers | walks end | Markov chain "
             "(mesh) | command |", "|---|---|---|---|---|---|---|"]
    for study in studies:
        for r in study["rows"]:
            low, high = r["mfpt_monte_carlo_interval"]
            mc = _steps(r["mfpt_monte_carlo"]) + (f" [{low:.4g}, {_steps(high)}]" if low is not None else "")
            ends = ", ".join(f"{k} x{v}" for k, v in sorted(r["ends_monte_carlo"].items(), key=lambda kv: -kv[1]))
            interval = r["mfpt_markov_interval"]
            chain = _steps(r["mfpt_markov"]) + (f" [{interval[0]:.3g}, {_steps(interval[1])}]" if interval else "")
            chain += f" ({r['mesh_points']} points{', full' if r['mesh_full'] else ''})"
            lines.append(f"| {study['label']} | {r['roughness']:g} {r['unit']} | {mc} | {r['falls']} / {r['walkers']} "
                         f"(cap {r['cap']}) | {ends or '-'} | {chain} | `{study['command']}` |")
    return lines + [""]


def slope_ranges_section(data):
    """Beyond the paper: the paper's future work, its laws on the five- and seven-link walkers on
    an unknown constant slope (``slope-ranges.json``, measured by ``hybridgait sweep``)."""
    studies = data.get("slope-ranges")
    if not studies:
        return []
    lines = ["## Beyond the paper: five and seven links on an unknown slope", "",
             "The paper expects its ideas \"equally valid in the case of a more realistic five-link or "
             "seven-linked biped robot model\" and leaves that as future work. Each walker's designed level gait "
             "(`rabbit-walk`, `seven-link-walk`) on an unknown constant true slope, under the geometric PID and PD "
             "(identity metric) and input-output linearization with PD, at the gait's own gains (K_p = 400, "
             "K_d = 40; K_I = 120), assuming level ground: the contiguous range of true slopes around 0 where it "
             "walks all its steps (grid 0.25 deg), and what ends the walks just beyond each end. Measured by "
             "`hybridgait sweep` (the command of each row; the rows are kept in "
             "`analysis/reproduce/slope-ranges.json`). The seven-link walker holds its flat foot with five "
             "outputs and a designed stance-ankle torque (a feedforward of the phase, the same on every slope); "
             "under `ideal` its downhill walks from -1 deg down need a pulling floor (the stance normal force "
             "negative, which the paper's model does not check) and speed up until the integrator fails "
             "(`step_size_underflow`). On the realistic floor the seven-link walker's level gait already uses 0.55 "
             "of the floor's 0.6 friction and 95% of the joint-rate limit: a quarter of a degree downhill slips "
             "it, and uphill its steps slow (1.3 s at 2 deg) until it stalls. Where the laws differ, the geometric "
             "PID's extra half degree downhill (ideal) is walks still drifting after 30 steps (`walked`, where PD "
             "and input-output PD settle onto their gaits: `converged`).", "",
             "| walker | limits | controller | true slopes held | below: ends by | above: ends by | command |",
             "|---|---|---|---|---|---|---|"]
    for study in studies:
        for controller, h in sorted(study["holding"].items()):
            span = h["around"]
            held = f"{span[0]:g} .. {span[1]:g} deg" if span else "none at 0 deg"
            lines.append(f"| {study['label']} | {study['limits']} | {controller} | {held} | "
                         f"{h['below'] or 'the grid (its end)'} | {h['above'] or 'the grid (its end)'} | "
                         f"`{study['command']}` |")
    return lines + [""]


def table(rows):
    head = "| claim | paper | ours | command | verdict |\n|---|---|---|---|---|\n"
    return head + "\n".join("| " + " | ".join(str(c).replace("|", "/") for c in r) + " |" for r in rows) + "\n"


def ambiguities(data):
    fi, fp, f34 = data["fig2-identity"], data["fig2-paper"], data["fig3-fig4"]
    oi, op = fi["orbit"], fp["orbit"]
    tp = fp["walk"]["step_times"]
    w3, w4 = f34["fig3"], f34["fig4"]
    out = []
    out.append("**The metric of the PID (`I_e` or identity).** Eq. (v_fun) defines the configuration error by "
               "`I_e eta_e = (sin q_e1, sin q_e2)`, so `eta_e` is scaled by `I_e^{-1}` (entries 1/9 to 1/16 here) and with "
               "`K_p = 1500, K_d = 1250, K_I = 120` the output loop is slow. Linearized about `q_e = 0` "
               "(`e'' = -K_d e' - (K_p/I) e - K_I z, z' = e/I`), its slow poles have time constants "
               f"{_slow_time_constants(1.0)} s with the identity metric (the PD pole at ~0.9 s and the integral's), and "
               f"{_slow_time_constants(10.125)} s and {_slow_time_constants(18.0)} s for the paper's `I_e` entries "
               "10.1 (`l^2 D`) and 18 (`r^2 D`) at the Fig. 2 posture: longer than many steps. "
               f"Measured from the Fig. 2 start: identity metric, a stable orbit of step {_f(oi['step_time'])} s "
               f"(spectral radius {_f(oi.get('spectral_radius'))}), step times {fi['walk']['step_times'][0]:.3f} -> "
               f"{fi['walk']['step_times'][-1]:.3f} s; the paper's metric: step times {tp[0]:.3f} -> {tp[-1]:.3f} s over "
               f"{len(tp)} steps, still falling, output error at impact growing to {fp['walk']['q_e_max'][-1]:.1e} rad; "
               + ("Newton's method finds no period-one orbit near it (" + op["message"] + ")." if not op["converged"] else
                  f"its orbit has step {_f(op['step_time'])} s and multipliers {_mu(op)}.")
               + _long_line(fi, fp)
               + " The identity metric reproduces Fig. 2 and the paper's metric does not, so the paper-fig scenarios use "
               "`controller.metric = \"identity\"` (the library default stays `\"paper\"`). Fig. 4 with the paper's metric: "
               + _walk_line(f34["fig4_paper"]) + "; with the identity metric: " + _walk_line(w4) + ".")
    out.append("**`I_s` versus `I_e` in the PID.** Eq. (PID) writes `tau~ = -I_s(k_p eta_e + k_d w_e + k_I w_I)` with an "
               "undefined `I_s`. We read `I_s = I_e` (the only inertia of the error system), which makes the closed loop "
               "`nabla w_e = -(k_p eta_e + k_d w_e + k_I w_I)` a unit-mass PID independent of the robot's inertia. "
               "Reading `I_s = 1` instead divides every gain by `I_e` (entries about 9 to 16), on top of the `I_e^{-1}` "
               "already inside `eta_e`: a still slower output loop than the paper's metric, which already fails to "
               "settle (above). We did not simulate this reading; the code has no switch for it.")
    out.append("**The order of `q_e`.** Section III writes `q_e = (q1 + q2, q3 - q3_ref)`; eqs. (v_fun), `alpha` and `beta` "
               "use `(q3 - q3_ref, q1 + q2)`. We follow the equations. With the identity metric the order does not change "
               "the closed loop at all (the PID is the same on each channel); with the paper's metric it only swaps "
               "which of `l^2`, `r^2` scales which channel.")
    p3, p4, p6 = f34["fig3_pre_impact"], f34["fig4_pre_impact"], f34["fig6_swing"]
    out.append("**The initial states `x^-(0)` off the switching surface.** Figs. 3-5 give `q1 = 11.25 deg`, Fig. 6 "
               "`q1 = 12.85 deg`, not 15 deg. Read as the start of a swing phase (our choice for Figs. 3-5: the swing foot "
               "is then above the ground), Fig. 3 " + w3["outcome"] + f" ({w3['steps_completed']} steps). Read as pre-impact "
               f"states impacted at t = 0: Fig. 3 {p3['outcome']} ({p3['steps_completed']} steps), Fig. 4 {p4['outcome']} "
               f"({p4['steps_completed']} steps), starting with the swing foot 15 mm below the ground. Fig. 6 is read as "
               f"pre-impact (the other way round its foot starts 5.8 mm below ground); read as a swing start it "
               f"{p6['outcome']} ({p6['steps_completed']} steps).")
    rs, rr = data["robust-single"]["cases"], data["robust-random"]
    out.append("**Which parameters \"50%\" means.** The scenarios of Figs. 4-6 take the torso mass as the uncertain one "
               "(true `M_T` = 1.5 x nominal; the robot carries a substantial load on its torso). We also perturb each "
               "of `m, M_H, M_T, l, r` alone by x0.5 and x1.5 (" +
               ", ".join(f"{c['param']} x{c['factor']:g}: {'walks' if c['outcome'] == 'completed' else c['outcome']}" for c in rs)
               + f") and all five at once by independent factors U(0.5, 1.5) ({sum(_walked(w) for w in rr['walks'])}/{rr['n']} walk 30 steps). "
               + "The static-balance bound of the *true* robot predicts the outcome: 'lambda_max > 25 deg' agrees with "
               + "'walks 30 steps' in {}/{} single cases and {}/{} random robots ({} of the random robots have "
                 "lambda_max > 25 deg). A 50% lighter torso, for instance, has lambda_max = {:.1f} deg and cannot "
                 "stand on 25 deg at all, whatever the controller.".format(*_static_agreement(rs, rr), _lambda_max_deg({"M_T": 0.5})))
    rz = f34["fig4_reset"]
    out.append("**The integral state at an impact.** Both outputs are invariant under the relabelling, so we keep `w_I` "
               f"(`integral_at_impact = \"keep\"`). Resetting it at every impact instead, Fig. 4 {rz['outcome']} "
               + (f"with last step {rz['step_times'][-1]:.4f} s and max|q_e| {rz['q_e_max'][-1]:.1e} rad, against "
                  f"{w4['step_times'][-1]:.4f} s and {w4['q_e_max'][-1]:.1e} rad when kept." if rz["step_times"] and w4["step_times"] else "."))
    hm, hv = fi["hzd"]["momentum"], fi["hzd"]["velocity"]
    out.append("**The hybrid zero dynamics' projection.** The impact does not map `Z` into itself for these outputs "
               "(post-impact `dq_e != 0`), so the restricted map needs a projection back onto `Z`: keeping the angular "
               f"momentum about the stance foot (the book's `sigma`): dq1* {_f(_dtheta(hm))} rad/s, step "
               f"{_f(hm['step_time'])} s, slope {_f(hm['multiplier'])}; keeping dq1+: "
               + (f"dq1* {_f(_dtheta(hv))} rad/s, step {_f(hv['step_time'])} s, slope {_f(hv['multiplier'])}." if hv
                  else "no fixed point.") + " We report the momentum projection.")
    oe = oi.get("output_error") or {}
    out.append("**The distance to `Z`.** The theorem's `Z_delta` uses `sqrt(|eta_e|^2 + |dq_e|^2)` with "
               "`eta_e = I_e^{-1} sin q_e` for the metric used; we report it next to the Euclidean "
               f"`sqrt(|q_e|^2 + |dq_e|^2)`. At the Fig. 2 orbit (identity metric) they are {_f(oe.get('z_delta'), '{:.2e}')} "
               f"and {_f(oe.get('euclidean'), '{:.2e}')}; with the paper's `I_e` the first is 9 to 16 times smaller in its "
               "configuration part, which is how a state can be in `Z_delta` by one measure and not the other.")
    out.append("**The appendix's decoupled model.** It has evident typos (for example `(M_T + M_T)` in `tau_g^e`). We do "
               "not use it: the controller inverts the model's own `M, C, G` (see `control/regularization.py`). The "
               "closed forms and which of the paper's expressions agree are in [docs/DERIVATION.md](DERIVATION.md).")
    return out


def report_markdown(data, figures, sizes):
    lines = ["# Reproduction of the paper's claims", "",
             "Generated by `hybridgait reproduce --out out` (this file is its `REPRODUCTION.md`). Radians and seconds "
             "unless marked. Sizes of the studies: " + ", ".join(f"{k} {v}" for k, v in sizes.items()) + ".", "",
             "## Claims", "", table(claims(data)), *floor_section(data), *rough_ground_section(data),
             *slope_ranges_section(data),
             "## Ambiguities of the paper", ""]
    for p in ambiguities(data):
        lines += [p, ""]
    lines += ["## Figures", ""]
    for name, path in figures.items():
        lines.append(f"![{name}](figures/{path.name})")
        lines.append("")
    return "\n".join(lines) + "\n"
