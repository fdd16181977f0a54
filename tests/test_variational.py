"""The return map's Jacobian from the variational equations and the saltation matrix
(``analysis.variational``): against identities it must obey exactly, against central
differences of the map (accurate to about 1e-6), and against itself at another tolerance."""

import numpy as np
import pytest

from hybridgait.analysis import ReturnMap, find_orbit, jacobian
from hybridgait.analysis.variational import flow_jacobian, impact_jacobian, post_impact
from hybridgait.scenarios import load_scenario
from hybridgait.sim.vector_field import vector_field, vector_field_jacobian


def orbit_map(name):
    orbit = find_orbit(name)
    assert orbit.converged, orbit.message
    P = ReturnMap(load_scenario(name).build().problem)
    return orbit, P, P.to_section(orbit.pre_q, orbit.pre_dq, orbit.pre_z)


@pytest.fixture(scope="module")
def compass():
    return orbit_map("compass-gait")


@pytest.fixture(scope="module")
def fig2():
    return orbit_map("paper-fig2")


def test_the_vector_field_is_the_plants_acceleration(compass):
    _, P, x = compass
    plant, n = P.problem.plant, P.n
    f = vector_field(P.problem, x)[0][0]
    np.testing.assert_allclose(f[:n], x[n:])
    np.testing.assert_allclose(f[n:], plant.acceleration(x[:n], x[n:], np.zeros(plant.m)), rtol=1e-13, atol=1e-12)


def test_liouville_the_passive_flow_keeps_phase_volume(compass):
    """In ``(q, p = M q')`` a passive walker's flow is Hamiltonian, so it keeps volume; in
    ``(q, q')`` that reads ``det Phi(T) = det M(q(0)) / det M(q(T))``, whatever the step."""
    _, P, x = compass
    n = P.n
    x_plus = post_impact(P.problem, x)
    T = P.step_time(x)
    x_end, Phi = flow_jacobian(P.problem, x_plus, T)
    M = P.problem.plant.mass_matrix
    expected = np.linalg.det(M(x_plus[:n])) / np.linalg.det(M(x_end[:n]))
    assert abs(np.linalg.det(Phi) / expected - 1.0) < 1e-10
    np.testing.assert_allclose(x_end, x, atol=1e-9)        # the flow ends where the orbit's step does


def test_the_impact_is_a_relabelling_and_linear_in_the_velocities(fig2):
    """``q+ = R q-`` and ``q'+ = A(q-) q'-``: ``dq+/dq = R``, ``dq+/dq' = 0``, and ``dq'+/dq'``
    applied to ``q'-`` gives ``q'+`` back (Euler's identity for a map linear in ``q'``)."""
    _, P, x = fig2
    n = P.n
    D = impact_jacobian(P.problem, x)
    np.testing.assert_allclose(D[:n, :n], P.problem.plant.relabel, atol=1e-12)
    np.testing.assert_allclose(D[:n, n:], 0.0, atol=1e-12)
    np.testing.assert_allclose(D[n:2 * n, n:2 * n] @ x[n:2 * n], post_impact(P.problem, x)[n:2 * n], atol=1e-11)


@pytest.mark.parametrize("name", ["compass-gait", "paper-fig2"])
def test_variational_jacobian_agrees_with_differences_of_the_map(name, compass, fig2):
    _, P, x = compass if name == "compass-gait" else fig2
    exact = P.jacobian(x)
    differences = jacobian(P, x, 1e-5)
    spread = np.abs(differences - jacobian(P, x, 3e-5)).max()      # the differences' own error
    assert np.abs(exact - differences).max() < max(3 * spread, 1e-6)
    # the map lands on its guard: DP's columns are tangent to it (the saltation matrix's doing)
    dg = np.zeros(x.size)
    dg[:P.n] = P.problem.guard.gradient(P.problem.plant, x[:P.n])
    assert np.abs(dg @ exact).max() < 1e-12 * np.abs(exact).max()


def test_variational_jacobian_converges_with_the_tolerance(fig2):
    _, P, x = fig2
    fine, loose = P.jacobian(x, rtol=1e-12), P.jacobian(x, rtol=1e-10)
    assert np.abs(fine - loose).max() < 1e-8
    assert np.abs(fine - P.jacobian(x, rtol=1e-13)).max() < 1e-10


def test_orbit_takes_the_variational_jacobian_where_the_map_is_smooth(fig2, compass):
    for orbit, _, _ in (fig2, compass):
        assert orbit.jacobian == "variational" and orbit.multiplier_accuracy < 1e-10
    baseline = find_orbit("grizzle2001")    # finite-time law: not differentiable on Z
    assert baseline.jacobian == "central differences"


def test_vector_field_jacobian_refuses_a_state_of_the_wrong_size(fig2):
    _, P, x = fig2
    with pytest.raises(ValueError, match="entries"):
        vector_field_jacobian(P.problem, x[:-1])
