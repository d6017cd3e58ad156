"""`Model.simulate` equals the CSV of `flexarm simulate`; sampled and callable torques repeat a
run exactly; a callable sees the state at the start of each step."""

import io

import numpy as np
import pytest

import flexarm


def csv_columns(text, dof):
    """The CSV of `flexarm simulate` as the dict that `Model.simulate` returns."""
    header, _, body = text.partition("\n")
    table = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2)
    assert header.split(",")[0] == "t" and table.shape[1] == 1 + 2 * dof + 5
    return {
        "t": table[:, 0],
        "q": table[:, 1 : 1 + dof],
        "qd": table[:, 1 + dof : 1 + 2 * dof],
        "tau": table[:, 1 + 2 * dof : 3 + 2 * dof],
        "a": table[:, 3 + 2 * dof : 5 + 2 * dof],
        "energy": table[:, 5 + 2 * dof],
    }


def assert_same_run(run, expected):
    assert sorted(run) == sorted(expected)
    for column, values in expected.items():
        assert run[column].shape == values.shape, column
        # The CSV writes every number in shortest round-trip form: the runs are bit-identical.
        assert np.array_equal(run[column], values), column


@pytest.mark.parametrize(
    "options, keywords",
    [
        ([], {}),
        (
            ["--modes", "1", "--payload-kg", "0.05", "--tip-loads", "as_printed"],
            {"modes_per_link": 1, "payload_kg": 0.05, "tip_loads": "as_printed"},
        ),
        (
            ["--modes", "3", "--payload-kg", "0.1", "--step", "0.0005", "--duration", "1"],
            {"modes_per_link": 3, "payload_kg": 0.1, "step": 5e-4, "duration": 1.0},
        ),
    ],
)
def test_a_run_equals_the_csv_of_flexarm_simulate(cli, options, keywords):
    model_keys = {"modes_per_link", "payload_kg", "tip_loads"}
    model = flexarm.Model(**{k: v for k, v in keywords.items() if k in model_keys})
    run = model.simulate(**{k: v for k, v in keywords.items() if k not in model_keys})
    assert_same_run(run, csv_columns(cli.stdout("simulate", *options), model.dof))


def test_the_paper_torque_is_the_bang_bang_profile_of_the_experiment():
    run = flexarm.Model().simulate()
    assert run["t"].shape == (5001,) and run["t"][-1] == 5.0
    # ±0.1 N m... as in model_spec/experiments/paper_payload_sweep.toml: +A then −A, then 0.
    amplitude = run["tau"][0]
    assert np.all(amplitude > 0)
    width = int(np.argmax(np.any(run["tau"] != amplitude, axis=1)))
    assert np.array_equal(run["tau"][width], -amplitude)
    assert np.all(run["tau"][2 * width :] == 0.0)
    assert np.all(run["tau"][:width] == amplitude)


def test_sampled_torque_repeats_a_run_exactly():
    model = flexarm.Model(payload_kg=0.02)
    run = model.simulate(duration=2.0)
    assert_same_run(model.simulate(duration=2.0, torque=run["tau"]), run)
    # Fewer samples than steps: the last one holds to the end.
    short = model.simulate(duration=2.0, torque=np.array([[0.1, -0.05], [0.0, 0.0]]))
    assert np.array_equal(short["tau"][0], [0.1, -0.05])
    assert np.all(short["tau"][1:] == 0.0)


def test_a_callable_sees_the_state_at_each_step_start_and_its_torque_is_held():
    model = flexarm.Model()
    step = 1e-3
    run = model.simulate(duration=1.0, step=step)
    calls = []

    def paper_torque(t, q, qd):
        calls.append((t, q.copy(), qd.copy()))
        return run["tau"][round(t / step)]

    replay = model.simulate(duration=1.0, step=step, torque=paper_torque)
    assert_same_run(replay, run)
    assert len(calls) == len(run["t"])
    for k, (t, q, qd) in enumerate(calls):
        assert t == run["t"][k]
        assert np.array_equal(q, run["q"][k]) and np.array_equal(qd, run["qd"][k])


def test_a_run_starts_from_the_given_state():
    model = flexarm.Model()
    q0 = np.array([0.2, -0.4, 0.01, 0.0, -0.005, 0.0])
    qd0 = np.array([0.5, 0.0, 0.0, 0.1, 0.0, 0.0])
    run = model.simulate(duration=0.5, torque=np.zeros((1, 2)), q0=q0, qd0=qd0)
    assert np.array_equal(run["q"][0], q0) and np.array_equal(run["qd"][0], qd0)
    assert run["energy"][0] == model.kinetic_energy(q0, qd0) + model.potential_energy(q0)
    # Unforced, the damped arm only loses energy.
    assert np.all(np.diff(run["energy"]) <= 1e-12 * run["energy"][0])


@pytest.mark.parametrize("modes", [1, 2])
def test_a_run_equals_the_numeric_reference_models_run(cli, modes):
    # An independent route: `flexarm simulate --backend numeric` integrates the same RK4 on M
    # and h from quadrature of the energies and automatic differentiation, not on the
    # generated closed form. 50 steps of the paper's manoeuvre with a payload.
    model = flexarm.Model(modes_per_link=modes, payload_kg=0.05)
    run = model.simulate(duration=0.05)
    options = ["--modes", str(modes), "--payload-kg", "0.05", "--duration", "0.05"]
    reference = csv_columns(cli.stdout("simulate", *options, "--backend", "numeric"), model.dof)
    for column, values in reference.items():
        # Relative to each coordinate's largest magnitude over the run (the modal
        # coordinates are ~1e-4 of the angles).
        scale = np.maximum(np.max(np.abs(values), axis=0), 1e-300)
        error = np.max(np.abs(run[column] - values), axis=0) / scale
        assert np.all(error <= 1e-8), (column, error)


def test_an_adaptive_run_equals_the_csv_of_flexarm_simulate_and_reports_its_cost(cli):
    options = ["--modes", "3", "--duration", "1", "--integrator", "dop853", "--rtol", "1e-8"]
    model = flexarm.Model(modes_per_link=3)
    run = model.simulate(duration=1.0, integrator="dop853", rtol=1e-8)
    stats = run.pop("stats")
    assert_same_run(run, csv_columns(cli.stdout("simulate", *options), model.dof))
    assert stats["accepted_steps"] > 0 and stats["jacobian_evaluations"] == 0
    assert stats["acceleration_evaluations"] >= 12 * stats["accepted_steps"]


@pytest.mark.parametrize(
    "keywords, field",
    [
        ({"integrator": "euler"}, "integrator"),
        ({"integrator": "dopri5", "rtol": 0.0}, "rtol"),
        ({"integrator": "dopri5", "rtol": float("nan")}, "rtol"),
        ({"integrator": "dopri5", "atol": -1.0}, "atol"),
    ],
)
def test_bad_integrators_and_tolerances_are_refused_naming_them(keywords, field):
    with pytest.raises(ValueError, match=field):
        flexarm.Model().simulate(duration=0.1, **keywords)
