"""The Dask example (python/examples/monte_carlo.py) as a test: on a LocalCluster of two
worker processes, addressed as a remote scheduler would be, a small sample in uneven chunks
gives, run for run and in order, the bits of the sequential runs in this process."""

import pathlib
import sys

import numpy as np
import pytest

import flexarm

distributed = pytest.importorskip("dask.distributed")

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
import monte_carlo  # noqa: E402

SAMPLES = 12
CHUNK_SIZE = 5  # two chunks of 5 and one of 2


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        yield cluster


def test_the_sweep_on_two_workers_equals_the_sequential_runs_bit_for_bit(cluster, tmp_path):
    header, rows, results = monte_carlo.main(
        [
            "--scheduler",
            cluster.scheduler_address,
            "--samples",
            str(SAMPLES),
            "--chunk-size",
            str(CHUNK_SIZE),
            "--out",
            str(tmp_path),
        ]
    )
    parameters = monte_carlo.draw_parameters(SAMPLES)
    runs = monte_carlo.runs_of(parameters)
    assert len(results) == SAMPLES
    for run, result in zip(runs, results):
        # Sequential, in this process: the run alone, and its metrics from the lone call.
        (alone,) = flexarm.simulate_many([run], outputs="metrics", threads=1)
        assert sorted(result) == sorted(alone)
        for key in alone:
            assert np.asarray(result[key]).tobytes() == np.asarray(alone[key]).tobytes(), key
        whole = flexarm.Model(spec=run["spec"], payload_kg=run["payload_kg"]).simulate()
        assert np.asarray(result["q_final"]).tobytes() == whole["q"][-1].tobytes()
        assert np.asarray(result["qd_final"]).tobytes() == whole["qd"][-1].tobytes()
    # The table: one row per run, its parameters first, no failure in the stated ranges.
    assert len(rows) == SAMPLES and header[:4] == list(monte_carlo.PARAMETERS)
    assert np.array_equal(np.array([row[:4] for row in rows]), parameters)
    assert all(row[-1] == "" for row in rows)
    written = (tmp_path / "monte_carlo.csv").read_text().splitlines()
    assert written[0] == ",".join(header) and len(written) == SAMPLES + 1
    # Every number in round-trip form: the file gives back the table's bits.
    for line, row in zip(written[1:], rows):
        assert [float(v) for v in line.split(",")[:-1]] == row[:-1] and line.endswith(",")


def test_the_draws_follow_the_stated_distributions():
    parameters = monte_carlo.draw_parameters(4000, seed=1)
    payload, ei, damping = parameters[:, 0], parameters[:, 1:3], parameters[:, 3]
    assert 0.0 <= payload.min() and payload.max() < 0.1
    assert 0.05 <= damping.min() and damping.max() < 0.15
    # log EI ~ Normal(0, 0.05): its sample mean and deviation within 5 standard errors.
    log_ei = np.log(ei)
    assert np.all(np.abs(log_ei.mean(axis=0)) < 5 * 0.05 / np.sqrt(4000))
    assert np.all(np.abs(log_ei.std(axis=0) / 0.05 - 1) < 5 / np.sqrt(2 * 4000))
