"""The terms of eq. 27, the energies and the tip positions from Python equal `flexarm eval
--json` at the same states to 1e-12; batches equal their rows; the forward dynamics solve
eq. 27."""

import numpy as np
import pytest

import flexarm
from conftest import assert_agrees, numbers, random_state

# (modes per link, tip-load preset, payload kg): every module, both presets, with payload.
MODELS = [
    (1, "physical", 0.0),
    (2, "physical", 0.0),
    (2, "as_printed", 0.05),
    (3, "physical", 0.1),
]


def model_options(modes, preset, payload):
    return ["--modes", str(modes), "--tip-loads", preset, "--payload-kg", repr(payload)]


@pytest.mark.parametrize("modes, preset, payload", MODELS)
def test_terms_equal_the_cli_json_at_random_states(cli, modes, preset, payload):
    model = flexarm.Model(payload_kg=payload, modes_per_link=modes, tip_loads=preset)
    rng = np.random.default_rng(12 + modes)
    for _ in range(3):
        q, qd = random_state(rng, model)
        expected = cli.json(
            "eval", *model_options(modes, preset, payload), "--q", numbers(q), "--qdot", numbers(qd)
        )
        assert_agrees(model.mass_matrix(q), expected["mass_matrix"])
        assert_agrees(model.rigid_terms(q, qd), expected["f"])
        assert_agrees(model.coupling_terms(q, qd), expected["g"])
        assert_agrees(model.bias(q, qd), np.add(expected["f"], expected["g"]))
        assert_agrees(model.stiffness, expected["stiffness"])
        assert_agrees(model.damping, expected["damping"])
        assert_agrees(model.kinetic_energy(q, qd), expected["kinetic_energy"])
        assert_agrees(model.potential_energy(q), expected["potential_energy"])
        assert_agrees(model.tip_positions(q), expected["tip_positions"])


def test_the_default_model_is_the_papers_table_one():
    model = flexarm.Model()
    assert (model.dof, model.modes_per_link) == (6, 2)
    assert model.coordinates == ["θ1", "θ2", "q11", "q12", "q21", "q22"]
    params = model.params
    assert params["link"] == [{"rho": 0.2, "ei": 1.0, "length": 0.5}] * 2
    assert params["hub"] == {"inertia": [0.02, 0.02], "gear_ratio": [1.0, 1.0], "motor2_mass": 1.0}
    assert params["payload"] == {"mass": 0.0, "inertia": 0.0}
    assert (params["modes_per_link"], params["tip_loads"]) == (2, "physical")


def test_params_rebuild_the_same_model(tmp_path):
    model = flexarm.Model(payload_kg=0.07, modes_per_link=3, tip_loads="as_printed")
    again = flexarm.Model(spec=model.params)
    assert again.params == model.params
    q, qd = random_state(np.random.default_rng(1), model)
    assert np.array_equal(again.mass_matrix(q), model.mass_matrix(q))
    # A spec file and the same spec as a dict are the same model.
    path = tmp_path / "arm.toml"
    path.write_text(
        'name = "file"\nmodes_per_link = 3\ntip_loads = "as_printed"\n'
        "[[link]]\nrho = 0.2\nei = 1.0\nlength = 0.5\n"
        "[[link]]\nrho = 0.2\nei = 1.0\nlength = 0.5\n"
        "[hub]\ninertia = [0.02, 0.02]\nmotor2_mass = 1.0\n"
        "[payload]\nmass = 0.07\n"
    )
    from_file = flexarm.Model(spec=str(path))
    assert np.array_equal(from_file.mass_matrix(q), model.mass_matrix(q))
    assert np.array_equal(flexarm.Model(spec=path).stiffness, model.stiffness)


def test_a_batch_of_states_gives_the_rows_of_single_calls():
    model = flexarm.Model()
    rng = np.random.default_rng(7)
    states = [random_state(rng, model) for _ in range(5)]
    q = np.array([s[0] for s in states])
    qd = np.array([s[1] for s in states])
    tau = rng.uniform(-0.2, 0.2, (5, 2))
    assert model.mass_matrix(q).shape == (5, 6, 6)
    assert model.tip_positions(q).shape == (5, 2, 2)
    for k in range(5):
        assert np.array_equal(model.mass_matrix(q)[k], model.mass_matrix(q[k]))
        assert np.array_equal(model.bias(q, qd)[k], model.bias(q[k], qd[k]))
        assert np.array_equal(model.rigid_terms(q, qd)[k], model.rigid_terms(q[k], qd[k]))
        assert np.array_equal(model.coupling_terms(q, qd)[k], model.coupling_terms(q[k], qd[k]))
        assert np.array_equal(
            model.acceleration(q, qd, tau)[k], model.acceleration(q[k], qd[k], tau[k])
        )
        assert model.kinetic_energy(q, qd)[k] == model.kinetic_energy(q[k], qd[k])
        assert model.potential_energy(q)[k] == model.potential_energy(q[k])
        assert np.array_equal(model.tip_positions(q)[k], model.tip_positions(q[k]))
    # A single state broadcasts against a batch; lists and integer arrays are accepted.
    assert np.array_equal(model.bias(q, qd[0])[3], model.bias(q[3], qd[0]))
    assert np.array_equal(model.mass_matrix(np.zeros(6, dtype=int)), model.mass_matrix([0.0] * 6))
    assert model.mass_matrix(np.zeros((0, 6))).shape == (0, 6, 6)


@pytest.mark.parametrize("modes", [1, 2, 3])
def test_the_acceleration_solves_eq_27(modes):
    # M Q̈ + h + D Q̇ + K Q = B τ with B τ = [G1 τ1, G2 τ2, 0, …], from the model's own terms.
    spec = flexarm.Model().params
    spec["hub"]["gear_ratio"] = [2.0, 0.5]
    model = flexarm.Model(spec=spec, modes_per_link=modes, payload_kg=0.03)
    rng = np.random.default_rng(40 + modes)
    for _ in range(5):
        q, qd = random_state(rng, model)
        tau = rng.uniform(-0.3, 0.3, 2)
        qdd = model.acceleration(q, qd, tau)
        force = np.zeros(model.dof)
        force[:2] = [2.0 * tau[0], 0.5 * tau[1]]
        left = model.mass_matrix(q) @ qdd + model.bias(q, qd) + model.damping @ qd + model.stiffness @ q
        assert_agrees(left, force, tolerance=1e-11)
