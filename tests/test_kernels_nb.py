"""The compiled kernels are the plain ones, for the paper's walker and for a generic five-link tree."""

import numpy as np
import pytest

from hybridgait.control import FiniteTimePFL, LinearOutputs
from hybridgait.model import PlanarBiped, impact_map
from hybridgait.sim import closed_loop
from hybridgait.sim.closed_loop_nb import closed_loop_packed
from hybridgait.sim.impact_nb import impact_packed
from hybridgait.sim.packing import pack_controller, pack_plant

from walkers import walker


def five_link(seed, slope=0.1):
    """A point-mass tree with five absolute angles (stance shank, thigh, torso, swing thigh,
    shank), four hip and knee torques: the generic model with other rows, not other code."""
    rng = np.random.default_rng(seed)
    s1, t1, t2, s2, torso = rng.uniform(0.4, 0.6, 5)
    coefficients = np.array([
        [s1 / 2, 0, 0, 0, 0], [s1, t1 / 2, 0, 0, 0], [s1, t1, torso, 0, 0],
        [s1, t1, 0, -t2 / 2, 0], [s1, t1, 0, -t2, -s2 / 2], [s1, t1, 0, 0, 0]])
    B = np.array([[-1, 0, 0, 0], [1, -1, 0, 0], [0, 1, 1, 0], [0, 0, -1, 1], [0, 0, 0, -1]], float)
    relabel = np.eye(5)[[4, 3, 2, 1, 0]]
    plant = PlanarBiped(coefficients=coefficients, masses=rng.uniform(1, 5, 6), hip=np.array([s1, t1, 0, 0, 0]),
                        swing_foot=np.array([s1, t1, 0, -t2, -s2]), B=B, relabel=relabel,
                        link_inertia=rng.uniform(0.01, 0.1, 5), slope=slope)
    outputs = LinearOutputs(H=np.delete(np.eye(5), 0, axis=0) + 0.1 * rng.normal(size=(4, 5)), ref=rng.normal(size=4))
    return plant, outputs, rng


def compare_rhs(plant, controller, states):
    f = closed_loop(plant, controller)
    rows = pack_plant(plant), pack_controller(controller)
    for x in states:
        np.testing.assert_allclose(closed_loop_packed(*rows, x), f(0.0, x), rtol=1e-11, atol=1e-9)


@pytest.mark.parametrize("kind", ["pid-paper", "pid-identity", "pd", "finite-time", "saturated"])
def test_compiled_rhs_is_the_plain_one(kind):
    plant, controller = walker(kind)[:2]
    rng = np.random.default_rng(0)
    n_x = 2 * plant.n + controller.n_states
    compare_rhs(plant, controller, [rng.normal(size=n_x) for _ in range(20)])


def test_compiled_rhs_and_impact_of_a_five_link_tree():
    plant, outputs, rng = five_link(3)
    nominal = PlanarBiped(coefficients=plant.coefficients * 1.1, masses=plant.masses, hip=plant.hip * 1.1,
                          swing_foot=plant.swing_foot * 1.1, B=plant.B, relabel=plant.relabel,
                          link_inertia=plant.link_inertia, slope=0.0)
    controller = FiniteTimePFL(nominal, outputs)   # the plain geometric PID's metrics are 2 x 2 only
    compare_rhs(plant, controller, [0.3 * rng.normal(size=10) for _ in range(20)])
    row = pack_plant(plant)
    for _ in range(20):
        q, dq = 0.3 * rng.normal(size=5), rng.normal(size=5)
        q_plus, dq_plus, impulse, vy = impact_packed(row, q, dq)
        ref = impact_map(plant, q, dq)
        np.testing.assert_allclose(q_plus, ref.q, atol=1e-12)
        np.testing.assert_allclose(dq_plus, ref.dq, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(impulse, ref.impulse, rtol=1e-10, atol=1e-10)
        assert vy == pytest.approx(ref.old_stance_foot_velocity[1], rel=1e-10, abs=1e-10)

