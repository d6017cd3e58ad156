"""`Model` of chains of one and three links (the numeric reference model): its coordinates,
torques and outputs have one entry per joint, motor and link, and it agrees with the
`flexarm` command, which runs the same model: `simulate` bit for bit with
`flexarm simulate`, `modal` with `flexarm modal`, `linearise` with `flexarm linearise`."""

import io

import numpy as np
import pytest

import flexarm

from conftest import REPO_ROOT

ONE_LINK = REPO_ROOT / "model_spec" / "specs" / "one_link.toml"
THREE_LINKS = REPO_ROOT / "model_spec" / "specs" / "three_links.toml"
EXPERIMENTS = REPO_ROOT / "model_spec" / "experiments"


def test_a_chain_names_a_joint_motor_and_link_each():
    model = flexarm.Model(spec=str(THREE_LINKS))
    assert (model.links, model.modes_per_link, model.dof) == (3, 2, 9)
    assert model.coordinates[:4] == ["θ1", "θ2", "θ3", "q11"]
    q = np.zeros(9)
    assert model.mass_matrix(q).shape == (9, 9)
    # The straight chain at rest: the ends of the links at 0.5, 1.0 and 1.5 m.
    assert np.allclose(model.tip_positions(q), [[0.5, 0.0], [1.0, 0.0], [1.5, 0.0]])
    assert model.acceleration(q, q, [0.1, 0.0, 0.0]).shape == (9,)
    with pytest.raises(ValueError, match=r"tau: expected shape \(3,\) or \(n, 3\)"):
        model.acceleration(q, q, [0.1, 0.0])


@pytest.mark.parametrize(
    "spec, experiment, links",
    [
        (ONE_LINK, "one_link_bang_bang.toml", 1),
        (THREE_LINKS, "three_links_bang_bang.toml", 3),
    ],
)
def test_simulate_equals_flexarm_simulate_for_a_chain(cli, spec, experiment, links):
    text = cli.stdout(
        "simulate",
        "--spec",
        str(spec),
        "--experiment",
        str(EXPERIMENTS / experiment),
        "--duration",
        "0.05",
    )
    header, _, body = text.partition("\n")
    table = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2)
    model = flexarm.Model(spec=str(spec))
    dof = model.dof
    assert table.shape[1] == 2 + 2 * dof + 2 * links
    assert header.split(",")[1 + 2 * dof : 1 + 2 * dof + links] == [
        f"tau{motor}" for motor in range(1, links + 1)
    ]
    # The experiments' bang-bang is +0.2 N m on every motor for the first second.
    torque = np.full((50, links), 0.2)
    run = model.simulate(duration=0.05, step=1e-3, torque=torque)
    assert run["tau"].shape == (51, links) and run["a"].shape == (51, links)
    assert np.array_equal(run["q"], table[:, 1 : 1 + dof])
    assert np.array_equal(run["qd"], table[:, 1 + dof : 1 + 2 * dof])
    assert np.array_equal(run["tau"], table[:, 1 + 2 * dof : 1 + 2 * dof + links])
    assert np.array_equal(run["energy"], table[:, -1])


def test_modal_and_linearise_of_a_chain_agree_with_the_command(cli):
    model = flexarm.Model(spec=str(THREE_LINKS))
    report = model.modal(joint_angles=[0.3, -0.2])
    expected = cli.json("modal", "--spec", str(THREE_LINKS), "--joint-angles", "0.3,-0.2")
    assert np.allclose(
        report["hubs_free"]["undamped_hz"], expected["hubs_free"]["undamped_hz"], rtol=1e-12
    )
    assert report["hubs_free"]["mode_shapes"].shape == (
        len(expected["hubs_free"]["undamped_hz"]),
        9,
    )
    a, b, c, d = model.linearise(tau=[0.1, 0.0, -0.1])
    assert (a.shape, b.shape, c.shape, d.shape) == ((18, 18), (18, 3), (6, 18), (6, 3))
    document = cli.json("linearise", "--spec", str(THREE_LINKS), "--tau", "0.1,0,-0.1")
    assert np.allclose(b, document["B"], rtol=1e-12, atol=0.0)
    with pytest.raises(ValueError, match="joint_angles: expected 2 angles"):
        model.modal(joint_angles=[0.1])
    with pytest.raises(ValueError, match="a single link has no joint 2"):
        flexarm.Model(spec=str(ONE_LINK)).modal(theta2=0.3)


def test_the_paper_torque_is_refused_for_a_chain_naming_the_field():
    model = flexarm.Model(spec=str(THREE_LINKS))
    with pytest.raises(ValueError, match=r"torque.amplitude: 2 entries for 3 links; expected 3"):
        model.simulate(duration=0.01)


def test_simulate_many_runs_chains_beside_two_links_as_model_simulate_does():
    # A sweep over payloads of one and three links, with a two-link run among them: each run
    # has the bits of its lone `Model.simulate`, and the metrics one entry per joint and link.
    torque = {1: np.full((30, 1), 0.2), 3: np.full((30, 3), 0.1), 2: np.full((30, 2), 0.2)}
    specs = {1: str(ONE_LINK), 3: str(THREE_LINKS), 2: None}
    runs = [
        {"spec": specs[links], "payload_kg": payload, "duration": 0.03, "torque": torque[links]}
        for links, payload in [(1, 0.0), (3, 0.05), (2, 0.0), (1, 0.1)]
    ]
    results = flexarm.simulate_many(runs, threads=2)
    for run, result in zip(runs, results):
        model = flexarm.Model(spec=run["spec"], payload_kg=run["payload_kg"])
        alone = model.simulate(duration=0.03, torque=run["torque"])
        for column in ("q", "qd", "tau", "a", "energy"):
            assert np.array_equal(result[column], alone[column]), column
    metrics = flexarm.simulate_many(runs, outputs="metrics", threads=2)
    assert metrics[1]["final_angle_rad"].shape == (3,)
    assert metrics[0]["residual_rms_m_s2"].shape == (1,)
    assert metrics[2]["final_angle_rad"].shape == (2,)
