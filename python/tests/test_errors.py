"""Bad input raises ValueError with the message of the `flexarm` command for the same input
(the command prints it as `error: …` and exits with 2)."""

import numpy as np
import pytest

import flexarm

REST = "0,0,0,0,0,0"


def message_of(call):
    with pytest.raises(ValueError) as raised:
        call()
    return str(raised.value)


@pytest.mark.parametrize(
    "keywords, options",
    [
        ({"payload_kg": -1.0}, ["--payload-kg", "-1"]),
        ({"payload_kg": float("nan")}, ["--payload-kg", "NaN"]),
        ({"modes_per_link": 4}, ["--modes", "4"]),
        ({"modes_per_link": 7}, ["--modes", "7"]),
        ({"spec": "no/such/spec.toml"}, ["--spec", "no/such/spec.toml"]),
    ],
)
def test_model_options_are_refused_as_the_cli_refuses_them(cli, keywords, options):
    expected = cli.error("eval", *options, "--q", REST, "--qdot", REST)
    assert message_of(lambda: flexarm.Model(**keywords)) == expected


def test_an_unknown_tip_load_preset_is_named(cli):
    message = message_of(lambda: flexarm.Model(tip_loads="bogus"))
    assert "bogus" in message
    # clap wraps the same message in its usage error.
    assert message in cli.run("eval", "--tip-loads", "bogus", "--q", REST, "--qdot", REST).stderr


def test_an_invalid_spec_file_or_dict_names_the_field(cli, tmp_path):
    spec = flexarm.Model().params
    spec["link"][1]["length"] = -0.5
    path = tmp_path / "bad.toml"
    text = (
        'name = "bad"\n[[link]]\nrho = 0.2\nei = 1.0\nlength = 0.5\n'
        "[[link]]\nrho = 0.2\nei = 1.0\nlength = -0.5\n[hub]\ninertia = [0.02, 0.02]\nmotor2_mass = 1.0\n"
    )
    path.write_text(text)
    expected = cli.error("eval", "--spec", str(path), "--q", REST, "--qdot", REST)
    assert message_of(lambda: flexarm.Model(spec=str(path))) == expected
    assert message_of(lambda: flexarm.Model(spec=spec)) == "link[2].length: must be > 0, got -0.5"
    spec["link"][1]["length"] = float("nan")
    assert message_of(lambda: flexarm.Model(spec=spec)) == "link[2].length: must be a finite number, got NaN"
    spec["link"][1]["length"] = 0.5
    spec["colour"] = "red"
    assert "unknown field `colour`" in message_of(lambda: flexarm.Model(spec=spec))
    del spec["colour"], spec["hub"]
    assert "missing field `hub`" in message_of(lambda: flexarm.Model(spec=spec))


@pytest.mark.parametrize(
    "keywords, options",
    [
        ({"step": -1e-3}, ["--step", "-0.001"]),
        ({"step": 0.0}, ["--step", "0"]),
        ({"duration": float("inf")}, ["--duration", "inf"]),
        ({"duration": 0.0015}, ["--duration", "0.0015"]),
    ],
)
def test_simulation_options_are_refused_as_the_cli_refuses_them(cli, keywords, options):
    expected = cli.error("simulate", *options)
    assert message_of(lambda: flexarm.Model().simulate(**keywords)) == expected


def test_a_step_rk4_cannot_keep_stable_is_refused_with_the_largest_stable_step(cli):
    expected = cli.error("simulate", "--modes", "3")
    message = message_of(lambda: flexarm.Model(modes_per_link=3).simulate())
    assert message == expected and "use a step of at most" in message


def test_states_of_the_wrong_shape_or_not_finite_are_named(cli):
    model = flexarm.Model()
    message = message_of(lambda: model.mass_matrix([1.0, 2.0, 3.0]))
    assert message == (
        "q: expected shape (6,) or (n, 6) (θ1, θ2, q11, q12, q21, q22) for 2 mode(s) per link, "
        "got shape (3,)"
    )
    # The CLI says the same of its comma-separated --q.
    assert "(θ1, θ2, q11, q12, q21, q22) for 2 mode(s) per link, got 3" in cli.error(
        "eval", "--q", "1,2,3", "--qdot", REST
    )
    nan_state = [0.0, 0.0, float("nan"), 0.0, 0.0, 0.0]
    assert "--" + message_of(lambda: model.mass_matrix(nan_state)) == cli.error(
        "eval", "--q", "0,0,NaN,0,0,0", "--qdot", REST
    )
    assert message_of(lambda: model.bias(np.zeros((2, 6)), [[0, 0, 0, np.inf, 0, 0]] * 2)) == (
        "qd: row 1, value 4 is not finite (inf)"
    )
    assert message_of(lambda: model.bias(np.zeros((2, 6)), np.zeros((3, 6)))) == (
        "qd: 3 rows, but q has 2"
    )
    assert message_of(lambda: model.acceleration(np.zeros(6), np.zeros(6), [1.0])).startswith(
        "tau: expected shape (2,) or (n, 2) (tau1, tau2), got shape (1,)"
    )
    assert message_of(lambda: model.simulate(q0=np.zeros((2, 6)))) == (
        "q0: expected one state of shape (6,), got a batch"
    )
    assert message_of(lambda: model.mass_matrix("θ")).startswith("q: not an array of numbers")


def test_a_non_finite_theta2_is_refused_as_the_cli_refuses_it(cli):
    expected = cli.error("modal", "--theta2", "NaN")
    assert "--" + message_of(lambda: flexarm.Model().modal(theta2=float("nan"))) == expected


def test_bad_torques_are_named():
    model = flexarm.Model()
    assert message_of(lambda: model.simulate(torque="bang")).startswith(
        'torque: expected "paper", an array of shape (n, 2) or a callable'
    )
    assert message_of(lambda: model.simulate(torque=np.zeros((4, 3)))).startswith(
        "torque: expected shape (2,) or (n, 2)"
    )
    assert message_of(lambda: model.simulate(torque=[[0.0, 0.0], [np.nan, 0.0]])) == (
        "torque: row 2, value 1 is not finite (NaN)"
    )
    assert message_of(lambda: model.simulate(torque=lambda t, q, qd: [0.0, 0.0, 0.0])) == (
        "the torque input failed at t = 0 s: the torque callable's result: expected shape (2,) "
        "or (n, 2) (tau1, tau2), got shape (3,)"
    )
    assert message_of(
        lambda: model.simulate(torque=lambda t, q, qd: [0.0, np.nan if t >= 0.25 else 0.0])
    ) == (
        "the torque input failed at t = 0.25 s: the torque callable's result: value 2 is not "
        "finite (NaN)"
    )


def test_an_exception_in_the_controller_propagates_unchanged():
    def controller(t, q, qd):
        if t >= 0.01:
            raise ZeroDivisionError("controller bug")
        return [0.0, 0.0]

    with pytest.raises(ZeroDivisionError, match="controller bug"):
        flexarm.Model().simulate(torque=controller)


def test_a_diverging_run_stops_with_the_time_and_the_cause():
    # Positive rate feedback on both joints, 50 N m s/rad against joint inertias of a few
    # 0.01 kg m² (M[1, 1]): growth rates of ~10³/s, beyond what a 1 ms RK4 step can follow,
    # so the state passes the divergence bound (1e6) within a few steps.
    def unstable(t, q, qd):
        return [50.0 * qd[0] + 1.0, 50.0 * qd[1]]

    message = message_of(lambda: flexarm.Model().simulate(torque=unstable))
    assert message.startswith("the run diverged at t = ") and "exceeds 1e6" in message
