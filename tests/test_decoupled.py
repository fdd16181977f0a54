"""The decoupled form of Section III derived symbolically, and the verdicts on the printed forms."""

from functools import lru_cache
from itertools import product
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from strategies import angles, rates, robots, vectors

from hybridgait.model import derivation as d
from hybridgait.model import paper_forms as pf


def test_d_is_16_det_m_over_mt_m_l2_r4():
    assert d.d_relation_residual() == 0


def test_pmj_is_block_diagonal_with_the_papers_inertias():
    df = d.decoupled_form()
    M = d.to_paper_variables(d.paper_layout(d.swing_dynamics().M))
    PMJ = (df.P * M * df.J).applyfunc(d.canonical)
    assert PMJ == sp.diag(df.I_e, df.I_z).applyfunc(d.canonical)


def test_p_needs_no_division_by_det_m():
    """Every entry of P is a trigonometric polynomial (denominators are parameters only)."""
    for entry in d.decoupled_form().P:
        assert sp.denom(sp.together(entry)).free_symbols <= {d.m, d.M_T, d.l, d.r}


@lru_cache(maxsize=None)
def _decoupled_numeric():
    df = d.decoupled_form()
    args = (d.m, d.M_H, d.M_T, d.l, d.r, d.g, d.lam, d.q1, d.alpha, d.beta, d.omega_e1, d.omega_e2, d.omega_1)
    exprs = (df.I_e, df.I_z, df.tau_e, df.tau_z, df.tau_g_e, df.tau_g_z, df.B_e, df.tau_u_z)
    return [sp.lambdify(args, x, "numpy") for x in exprs]


@given(robots(inertias=False), angles, rates, vectors(2, -20, 20))
def test_derived_terms_reconstruct_the_swing_dynamics(robot, q, dq, u):
    """With q'' of the numeric model: I_e w_e' + tau_e + tau_g^e = B_e u and the zero-dynamics row."""
    qdd = robot.acceleration(q, dq, u)
    p = robot.parameters
    x = (p["m"], p["M_H"], p["M_T"], p["l"], p["r"], robot.g, robot.slope, q[0], 2 * (q[0] - q[2]),
         2 * (q[0] - q[1]), dq[2], dq[0] + dq[1], dq[0])
    I_e, I_z, tau_e, tau_z, tau_ge, tau_gz, B_e, tau_uz = (np.asarray(f(*x), float) for f in _decoupled_numeric())
    w_e_dot = np.array([qdd[2], qdd[0] + qdd[1]])
    lhs_e = I_e @ w_e_dot + tau_e.ravel() + tau_ge.ravel()
    lhs_z = I_z * qdd[0] + tau_z + tau_gz
    scale = 1.0 + np.max(np.abs(I_e @ w_e_dot)) + np.max(np.abs(tau_e)) + np.max(np.abs(tau_ge))
    assert np.max(np.abs(lhs_e - B_e @ u)) <= 1e-10 * scale
    assert abs(lhs_z - (tau_uz @ u).item()) <= 1e-10 * (1.0 + abs(I_z * qdd[0]) + abs(tau_z) + abs(tau_gz))


# -- verdicts: what the comparison finds, each checked by hand in docs/DERIVATION.md ----------------
EXPECTED_AGREE_AS_PRINTED = {
    "I (mass-inertia tensor)": True, "G (gravity, right-hand side)": True, "B (input matrix)": True,
    "Gamma(q, q') of the swing dynamics": True, "D = 16 det M / (M_T m l^2 r^4)": True,
    "I_e (through I_e^{-1} B_e = d omega_e'/du)": True, "I_z (through I_z^{-1} tau_u^z = d omega_1'/du)": True,
    "B_e11": True, "B_e12": True, "B_e21": True, "B_e22": True, "tau_u^z row": True,
    "tau_e row 1": False, "tau_e row 2": True, "tau_z": False, "tau_g^e row 1": True, "tau_g^e row 2": False,
    "tau_g^z": False, "Gamma(q_s, omega_s) vs Levi-Civita of I_e on G_e": False,
    "Gamma(q_s, omega_s): compatible with I_e along the motion": True,
    "I_z connection term -M_T r l sin(theta_1)": False,
}
EXPECTED_AGREE_FIXED = {
    "tau_e row 1": True, "tau_z": True, "tau_g^e row 2": True, "tau_g^z": True,
    "Gamma(q_s, omega_s) vs Levi-Civita of I_e on G_e": True,
    "I_z connection term -M_T r l sin(theta_1)": False,
}


@pytest.fixture(scope="module")
def verdicts():
    return {v.name: v for v in pf.paper_verdicts()}


def test_every_printed_form_has_a_verdict(verdicts):
    assert set(verdicts) == set(EXPECTED_AGREE_AS_PRINTED)


@pytest.mark.parametrize("name", sorted(EXPECTED_AGREE_AS_PRINTED))
def test_verdict_as_printed(verdicts, name):
    v = verdicts[name]
    assert v.agrees is EXPECTED_AGREE_AS_PRINTED[name]
    # decisive, not marginal: agreement to rounding, disagreement by a lot
    assert v.error < 1e-12 if v.agrees else v.error > 1e-2


@pytest.mark.parametrize("name", sorted(EXPECTED_AGREE_FIXED))
def test_verdict_with_the_fix(verdicts, name):
    v = verdicts[name]
    assert v.agrees_fixed is EXPECTED_AGREE_FIXED[name]
    assert v.error_fixed < 1e-12 if v.agrees_fixed else v.error_fixed > 1e-2


def test_other_samples_give_the_same_verdicts(verdicts):
    again = {v.name: (v.agrees, v.agrees_fixed) for v in pf.paper_verdicts(n_samples=25, seed=7)}
    assert again == {k: (v.agrees, v.agrees_fixed) for k, v in verdicts.items()}


@pytest.mark.parametrize("name", sorted(pf.CORRECTED_FORMS))
def test_every_correction_is_needed(name):
    """All corrections together agree with the derivation; dropping any one of them does not."""
    form, n = pf.CORRECTED_FORMS[name]
    derived = {"tau_e row 1": d.decoupled_form().tau_e[0], "tau_z": d.decoupled_form().tau_z,
               "tau_g^e row 2": d.decoupled_form().tau_g_e[1], "tau_g^z": d.decoupled_form().tau_g_z}[name]
    samples = pf.random_samples(20, seed=3)
    for flags in product((False, True), repeat=n):
        err = pf.relative_error(pf._f(derived), pf._f(form(*flags)), samples)
        assert (err < 1e-12) is all(flags), (flags, err)


def test_printed_tau_g_z_is_right_on_flat_ground_only():
    samples = pf.random_samples(20, seed=5)
    flat = [{**s, d.lam: 0.0} for s in samples]
    derived, printed = pf._f(d.decoupled_form().tau_g_z), pf._f(pf.tau_gz())
    assert pf.relative_error(derived, printed, flat) < 1e-12
    assert pf.relative_error(derived, printed, samples) > 1e-2


def test_the_printed_output_connection_is_levi_civita_exactly_when_q1_is_still():
    samples = [{**s, d.omega_1: 0.0, d.dq1: 0.0, d.dq2: s[d.omega_e2]} for s in pf.random_samples(20, seed=9)]
    lc = pf._f(d.I_e.inv() * d.output_levi_civita())
    assert pf.relative_error(lc, pf._f(pf.GAMMA_E_PRINTED), samples) < 1e-12


def test_docs_table_is_the_generated_one():
    doc = Path(__file__).resolve().parents[1] / "docs" / "DERIVATION.md"
    if not doc.exists():
        pytest.skip("docs not present")
    assert pf.verdict_table_markdown() in doc.read_text()


def test_the_fully_corrected_forms_equal_the_derivation_symbolically():
    df = d.decoupled_form()
    derived = {"tau_e row 1": df.tau_e[0], "tau_z": df.tau_z, "tau_g^e row 2": df.tau_g_e[1],
               "tau_g^z": df.tau_g_z}
    for name, (form, n) in pf.CORRECTED_FORMS.items():
        assert d.canonical(form(*([True] * n)) - derived[name]) == 0, name
