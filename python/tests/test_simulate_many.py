"""`flexarm.simulate_many` gives, in the order of its runs, the bits of each lone
`Model(...).simulate(...)` whatever the thread count; its metrics are the last sample of the
run, the reproduction's Table II and the RMS and peak of the free decay; a failing run is an
error at its index that leaves the others whole."""

import json

import numpy as np
import pytest

import flexarm

MODEL_KEYS = ("spec", "payload_kg", "modes_per_link", "tip_loads", "foreshortening")


def lone_run(run):
    """The run as one `Model.simulate` call."""
    model = flexarm.Model(**{k: v for k, v in run.items() if k in MODEL_KEYS})
    return model.simulate(**{k: v for k, v in run.items() if k not in MODEL_KEYS})


def same_bits(a, b):
    """Arrays or floats with the same shape, dtype and bytes (NaN equals NaN, −0.0 differs
    from 0.0)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def assert_same_dict(result, expected):
    assert sorted(result) == sorted(expected)
    for key in expected:
        if isinstance(expected[key], dict):  # an adaptive run's integer counts
            assert result[key] == expected[key], key
        else:
            assert same_bits(result[key], expected[key]), key


def mixed_runs():
    """Runs over every argument: payloads, mode counts, tip loads, a spec dict, sampled
    torques, initial states, steps, durations and integrators."""
    spec = flexarm.Model().params
    spec["link"][1]["ei"] = 1.3
    rng = np.random.default_rng(7)
    return [
        {},
        {"payload_kg": 0.05, "duration": 1.0},
        {"modes_per_link": 1, "tip_loads": "hinged", "duration": 0.5, "step": 5e-4},
        {"modes_per_link": 3, "payload_kg": 0.1, "duration": 0.4, "step": 5e-4},
        {"spec": spec, "torque": rng.uniform(-0.1, 0.1, (300, 2)), "duration": 0.6},
        {"q0": [0.1, -0.2, 0.01, 0.0, -0.01, 0.0], "qd0": [0.5, 0, 0, 0, 0, 0], "duration": 0.3},
        {"modes_per_link": 1, "torque": "paper", "payload_kg": 0.02, "duration": 2.5},
        {"integrator": "dopri5", "rtol": 1e-8, "atol": 1e-10, "duration": 1.5},
        {"integrator": "sdirk4", "modes_per_link": 3, "payload_kg": 0.1, "duration": 0.4},
    ]


@pytest.mark.parametrize("threads", [1, 2, None])
def test_full_outputs_are_the_lone_runs_bit_for_bit_in_input_order(threads):
    runs = mixed_runs()
    results = flexarm.simulate_many(runs, threads=threads)
    assert len(results) == len(runs)
    for run, result in zip(runs, results):
        assert_same_dict(result, lone_run(run))


def test_metrics_are_the_last_sample_and_the_free_decay_of_the_full_run():
    runs = mixed_runs()
    full = flexarm.simulate_many(runs, outputs="full")
    metrics = flexarm.simulate_many(runs, outputs="metrics")
    for whole, kept in zip(full, metrics):
        assert same_bits(kept["t_final"], whole["t"][-1])
        assert same_bits(kept["q_final"], whole["q"][-1])
        assert same_bits(kept["qd_final"], whole["qd"][-1])
        assert same_bits(kept["final_angle_rad"], whole["q"][-1, :2])
        # The residual window: from the first sample of the torque's zero tail to the end.
        on = np.flatnonzero(np.any(whole["tau"] != 0.0, axis=1))
        start = 0 if on.size == 0 else on[-1] + 1
        if start == len(whole["t"]):
            assert np.isnan(kept["residual_start_s"])
            assert np.all(np.isnan(kept["residual_rms_m_s2"]))
            continue
        free = whole["a"][start:]
        assert kept["residual_start_s"] == whole["t"][start]
        assert np.array_equal(kept["residual_peak_m_s2"], np.max(np.abs(free), axis=0))
        rms = np.sqrt(np.mean(free**2, axis=0))
        assert np.allclose(kept["residual_rms_m_s2"], rms, rtol=1e-13, atol=0.0)
    # The paper's torque ends at 2 s; a random torque to the end leaves no window.
    assert metrics[0]["residual_start_s"] == 2.0
    assert np.isnan(metrics[4]["residual_start_s"])


def test_step_metrics_are_table_ii_of_the_reproduction(tmp_path):
    flexarm.reproduce(tmp_path, figures=False)
    # Python's float parser is correctly rounded: the file's shortest round-trip numbers are
    # the reproduction's bits.
    reproduction = json.loads((tmp_path / "results.json").read_text())["reproduction"]
    physical = reproduction["presets"][0]
    assert physical["preset"] == "physical"
    payloads = [run["payload_kg"] for run in physical["runs"]]
    metrics = flexarm.simulate_many([{"payload_kg": m} for m in payloads], outputs="metrics")
    keys = (
        "final_angle_rad",
        "rise_time_s",
        "settling_time_s",
        "overshoot_percent",
        "peak_angle_rad",
        "peak_time_s",
    )
    for run, kept in zip(physical["runs"], metrics):
        for link in range(2):
            steps = run["links"][link]["steps"]
            for key in keys:
                assert kept[key][link] == steps[key], (run["payload_kg"], link, key)


def test_a_failing_run_is_an_error_at_its_index_and_the_others_are_whole():
    runs = [
        {"payload_kg": 0.05, "duration": 0.5},
        {"payload_kg": -1.0},
        {"step": 0.1, "duration": 1.0},
        {"q0": [0.0, 0.0, 0.0]},
        {"modes_per_link": 1, "duration": 0.5},
        {"payload_kg": "heavy"},
        {"integrator": "dopri5", "rtol": 0.0},
        {"integrator": "rk45"},
    ]
    for outputs in ("full", "metrics"):
        results = flexarm.simulate_many(runs, outputs=outputs, threads=2)
        assert [isinstance(r, flexarm.RunError) for r in results] == [
            False,
            True,
            True,
            True,
            False,
            True,
            True,
            True,
        ]
        assert "rtol" in str(results[6]) and "integrator" in str(results[7])
        for index in (1, 2, 3, 6, 7):
            error = results[index]
            assert isinstance(error, ValueError) and error.index == index
            # The message of the lone call, after the run's number (from 1).
            with pytest.raises(ValueError) as lone:
                lone_run(runs[index])
            assert str(error) == f"run {index + 1}: {lone.value}"
        assert str(results[5]).startswith("run 6: payload_kg: ")
        if outputs == "full":
            assert_same_dict(results[0], lone_run(runs[0]))
            assert_same_dict(results[4], lone_run(runs[4]))


def test_a_malformed_call_raises_before_any_run():
    with pytest.raises(TypeError, match='run 2: unknown key "payload"'):
        flexarm.simulate_many([{}, {"payload": 0.1}])
    with pytest.raises(TypeError, match="run 1 is a list"):
        flexarm.simulate_many([[0.1]])
    with pytest.raises(TypeError, match="run 1: torque: a callable"):
        flexarm.simulate_many([{"torque": lambda t, q, qd: [0.0, 0.0]}])
    with pytest.raises(ValueError, match='outputs: expected "full" or "metrics"'):
        flexarm.simulate_many([{}], outputs="all")
    for threads in (0, -2):
        with pytest.raises(ValueError, match=f"threads: must be at least 1, got {threads}"):
            flexarm.simulate_many([{}], threads=threads)
    assert flexarm.simulate_many([]) == []
