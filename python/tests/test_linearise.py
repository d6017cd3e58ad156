"""`Model.linearise` equals `flexarm linearise --json` at the same operating points, and at
rest it equals the linearisation the LQR example builds by hand from M, K and D."""

import sys
from pathlib import Path

import numpy as np
import pytest

import flexarm
from conftest import assert_agrees, numbers, random_state

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import lqr  # noqa: E402

ALL_OUTPUTS = ["theta1", "theta2", "v1", "v2", "p2x", "p2y", "p3x", "p3y", "a1", "a2"]


@pytest.mark.parametrize("modes, payload, seed", [(1, 0.0, 1), (2, 0.05, 2), (3, 0.1, 3)])
def test_linearise_equals_the_cli_json(cli, modes, payload, seed):
    model = flexarm.Model(modes_per_link=modes, payload_kg=payload)
    rng = np.random.default_rng(seed)
    q, qd = random_state(rng, model)
    tau = rng.uniform(-0.5, 0.5, 2)
    outputs = ALL_OUTPUTS + [f"q{link}{mode}" for link in (1, 2) for mode in range(1, modes + 1)]
    a, b, c, d = model.linearise(q=q, qd=qd, tau=tau, outputs=outputs)
    expected = cli.json(
        "linearise",
        "--modes", str(modes),
        "--payload-kg", repr(payload),
        f"--q={numbers(q)}",
        f"--qdot={numbers(qd)}",
        f"--tau={numbers(tau)}",
        "--outputs", ",".join(outputs),
    )
    assert expected["outputs"] == outputs
    for name, actual in zip("ABCD", (a, b, c, d)):
        assert_agrees(actual, expected[name])


def test_the_defaults_are_rest_and_the_tables_outputs(cli):
    model = flexarm.Model()
    a, b, c, d = model.linearise()
    assert a.shape == (12, 12) and b.shape == (12, 2) and c.shape == (4, 12) and d.shape == (4, 2)
    expected = cli.json("linearise")
    assert expected["outputs"] == ["theta1", "theta2", "a1", "a2"]
    for name, actual in zip("ABCD", (a, b, c, d)):
        assert_agrees(actual, expected[name])


@pytest.mark.parametrize("theta", [(0.0, 0.0), (0.6, -0.4)])
def test_at_rest_it_is_the_lqr_examples_linearisation(theta):
    model = flexarm.Model(payload_kg=0.05)
    a_hand, b_hand = lqr.linearised_at_rest(model, np.array(theta))
    q = np.zeros(model.dof)
    q[:2] = theta
    a, b, _, _ = model.linearise(q=q)
    assert_agrees(a, a_hand, 1e-10)
    assert_agrees(b, b_hand, 1e-10)


def test_bad_operating_points_and_outputs_are_value_errors():
    model = flexarm.Model()
    with pytest.raises(ValueError, match="q"):
        model.linearise(q=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="tau"):
        model.linearise(tau=[0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="theta3"):
        model.linearise(outputs=["theta1", "theta3"])
