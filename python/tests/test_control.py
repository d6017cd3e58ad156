"""Input shapers and experiments with a shaper or a controller from Python, against the
`flexarm` command and against scipy's discrete Riccati solver."""

import pathlib

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are
from scipy.signal import cont2discrete

import flexarm
from conftest import REPO_ROOT, assert_agrees

EXPERIMENTS = REPO_ROOT / "model_spec" / "experiments"


@pytest.mark.parametrize("kind", ["zv", "zvd", "ei"])
def test_a_shaper_is_what_flexarm_shape_prints(cli, kind):
    shaper = flexarm.shaper(kind, payload_kg=0.06, cancel=2)
    printed = cli.json("shape", "--shaper", kind, "--payload-kg", "0.06", "--cancel", "2")
    assert shaper == printed
    amplitudes = [impulse["amplitude"] for impulse in shaper["impulses"]]
    times = [impulse["time_s"] for impulse in shaper["impulses"]]
    assert abs(sum(amplitudes) - 1.0) < 1e-14
    assert times[0] == 0.0 and all(a < b for a, b in zip(times, times[1:]))


def test_modes_chosen_by_number_and_bad_input_name_the_argument():
    # At 0 g hubs-free mode 3 is overdamped (`flexarm modal`); modes 1, 2 and 4 oscillate.
    by_number = flexarm.shaper("zv", cancel=[1, 4])
    lowest = flexarm.shaper("zv", cancel=2)
    assert len(by_number["modes"]) == 2
    assert by_number["modes"][0] == lowest["modes"][0]
    with pytest.raises(ValueError, match="mode 3 is overdamped"):
        flexarm.shaper("zv", cancel=3)
    with pytest.raises(ValueError, match="kind"):
        flexarm.shaper("zvdd")
    with pytest.raises(ValueError, match=r"cancel\[1\]"):
        flexarm.shaper("zv", cancel=[9])
    with pytest.raises(ValueError, match="tolerance"):
        flexarm.shaper("zv", tolerance=0.1)


def test_an_experiment_with_a_shaper_runs_as_flexarm_simulate_measures_it(cli):
    path = EXPERIMENTS / "shaped_zvd.toml"
    result = flexarm.run_experiment(str(path))
    printed = cli.json("simulate", "--experiment", str(path))
    for key in ["window_s", "move_time_s", "peak_torque_nm"]:
        assert_agrees(result["metrics"][key], printed["metrics"][key], tolerance=0.0)
    for key in ["end_point_acceleration", "tip_deflection"]:
        for statistic in ["rms", "peak"]:
            assert_agrees(
                result["metrics"][key][statistic], printed["metrics"][key][statistic], tolerance=0.0
            )
    assert result["shaper"]["impulses"] == printed["shaper"]["impulses"]
    assert result["run"]["q"].shape == (5001, 6)


def test_the_lqr_gain_is_scipys_for_the_linearised_arm():
    # Route 2: scipy's DARE on the ZOH discretisation of Model.linearise at the set-point.
    path = EXPERIMENTS / "lqr_setpoint.toml"
    result = flexarm.run_experiment(str(path), payload_kg=0.05)
    gain = np.array(result["lqr"]["gain"])
    model = flexarm.Model(payload_kg=0.05)
    dof = model.dof
    q = np.zeros(dof)
    q[:2] = [0.6, -0.4]
    a, b, *_ = model.linearise(q=q)
    ad, bd, *_ = cont2discrete((a, b, np.eye(2 * dof), np.zeros((2 * dof, 2))), 1e-3, method="zoh")
    weights = np.zeros(2 * dof)
    weights[:2] = 10.0
    weights[dof : dof + 2] = 1.0
    p = solve_discrete_are(ad, bd, np.diag(weights), np.eye(2))
    expected = np.linalg.solve(np.eye(2) + bd.T @ p @ bd, bd.T @ p @ ad)
    assert np.max(np.abs(gain - expected)) < 1e-6 * np.max(np.abs(expected))
    assert result["lqr"]["spectral_radius"] < 1.0
