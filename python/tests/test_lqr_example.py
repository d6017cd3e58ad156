"""The LQR example (python/examples/lqr.py) as a test: its linearisation is the Jacobian of
the model's forward dynamics at rest, its discrete closed loop is stable, and in the nonlinear
closed-loop simulation θ settles to its target with the links straight."""

import pathlib
import sys

import numpy as np
import pytest

import flexarm
from conftest import assert_agrees

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
import lqr  # noqa: E402


@pytest.fixture(scope="module")
def model():
    return flexarm.Model(payload_kg=0.05)


@pytest.mark.parametrize("modes", [1, 2, 3])
def test_the_linearisation_at_rest_is_the_jacobian_of_the_forward_dynamics(modes):
    # Central differences of Model.acceleration (the Rust forward dynamics of eq. 27, h
    # included) at rest at the target: an independent route to (A, B) of the example.
    spec = flexarm.Model().params
    spec["hub"]["gear_ratio"] = [2.0, 0.5]
    model = flexarm.Model(spec=spec, modes_per_link=modes, payload_kg=0.05)
    dof = model.dof
    a, b = lqr.linearised_at_rest(model, lqr.TARGET)
    rest = np.zeros(dof)
    rest[:2] = lqr.TARGET

    def velocity_field(x, u):
        return np.concatenate([x[dof:], model.acceleration(rest + x[:dof], x[dof:], u)])

    delta = 1e-6
    columns = [
        (velocity_field(delta * e, np.zeros(2)) - velocity_field(-delta * e, np.zeros(2)))
        / (2 * delta)
        for e in np.eye(2 * dof)
    ]
    inputs = [
        (velocity_field(np.zeros(2 * dof), delta * e) - velocity_field(np.zeros(2 * dof), -delta * e))
        / (2 * delta)
        for e in np.eye(2)
    ]
    # Truncation O(δ²) vanishes (h is quadratic in Q̇ and zero with its derivatives at rest);
    # what is left is round-off of the differences, ~1e-16 · |Q̈| / δ.
    assert_agrees(np.array(columns).T, a, tolerance=1e-7)
    assert_agrees(np.array(inputs).T, b, tolerance=1e-7)


def test_the_discrete_closed_loop_is_stable(model):
    from scipy.signal import cont2discrete

    a, b = lqr.linearised_at_rest(model, lqr.TARGET)
    gain = lqr.design(model)
    n = len(a)
    ad, bd, *_ = cont2discrete((a, b, np.eye(n), np.zeros((n, 2))), lqr.STEP, method="zoh")
    assert np.max(np.abs(np.linalg.eigvals(ad - bd @ gain))) < 1.0


def test_theta_settles_to_its_target_under_lqr(model):
    run = lqr.closed_loop(model, lqr.design(model), duration=5.0)
    theta, modal = run["q"][:, :2], run["q"][:, 2:]
    # Within 2 % of the move (12 and 8 mrad) after 3 s, and to within 1 mrad at 5 s.
    assert lqr.settling_time(run) < 3.0
    assert np.all(np.abs(theta[-1] - lqr.TARGET) < 1e-3)
    # At rest, with the links straight again (modal coordinates < 1 % of their peak).
    assert np.all(np.abs(run["qd"][-1, :2]) < 1e-2)
    assert np.all(np.abs(modal[-1]) <= 0.01 * np.max(np.abs(modal)))
    # The torque the controller asked for at each step is what was held over it.
    setpoint = np.concatenate([lqr.TARGET, np.zeros(model.dof - 2)])
    state = np.hstack([run["q"] - setpoint, run["qd"]])
    assert_agrees(run["tau"][:-1], -(state @ lqr.design(model).T)[:-1])
