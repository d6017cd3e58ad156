"""A Monte Carlo sweep of the paper's manoeuvre on a Dask cluster.

The paper's arm (Table I, 2 modes per link) under its bang-bang torque for 5 s at 1 ms, with
uncertain payload, flexural rigidity and damping drawn from these distributions (one seeded
numpy generator, so a seed gives the same sample everywhere):

- payload mass ``M_p ~ Uniform(0, 0.1)`` kg (the paper's range);
- flexural rigidity of each link, independently, ``EI_i = 1.0 exp(0.05 z)`` N m² with
  ``z ~ Normal(0, 1)`` (log-normal about Table I's 1.0, about ±5 % at one sigma);
- damping factor ``c ~ Uniform(0.05, 0.15)`` √kg in ``d_ij = c √K_ij`` (the paper's 0.1 ± 50 %).

Each run is a dict of plain numbers and a spec dict (what ``flexarm.simulate_many`` takes),
so what travels to the workers is a few hundred bytes per run, never a ``flexarm.Model``: each
worker builds its models from the specs. The runs go to the workers in chunks (one Dask task
per chunk, ``simulate_many(chunk, outputs="metrics", threads=1)``: the worker's threads give
the parallelism, each task runs on one core); the metrics come back in the order of the
runs, one row of the table per run, and the figure shows the distribution of the residual
vibration of link 2's end point.

    python python/examples/monte_carlo.py                       # a LocalCluster, 2 workers
    python python/examples/monte_carlo.py --scheduler tcp://10.0.0.5:8786 --samples 100000

On a cluster, every worker needs ``flexarm`` installed (``pip install ./python``) and the
same Python as the client. The table is ``monte_carlo.csv`` in ``--out``; the figure,
``residual_vibration.png``, needs matplotlib (it is skipped without it).
"""

import argparse
import csv
import pathlib
import time

import numpy as np

import flexarm

#: Runs per Dask task: 100 runs make a task of about 1 s of CPU, and Dask's cost per task a
#: few per cent of it (benches/README.md, "Sweeps": 3.5 % of a run on a loaded LocalCluster).
CHUNK_SIZE = 100

#: The sampled parameters, in the order of the table's first columns.
PARAMETERS = ("payload_kg", "ei1", "ei2", "damping_factor")

#: The metrics of a run that the table keeps: (column, key of the metrics dict, entry).
METRICS = (
    ("theta1_final_rad", "final_angle_rad", 0),
    ("theta2_final_rad", "final_angle_rad", 1),
    ("theta2_rise_time_s", "rise_time_s", 1),
    ("theta2_settling_time_s", "settling_time_s", 1),
    ("theta2_overshoot_percent", "overshoot_percent", 1),
    ("a1_residual_rms_m_s2", "residual_rms_m_s2", 0),
    ("a2_residual_rms_m_s2", "residual_rms_m_s2", 1),
    ("a2_residual_peak_m_s2", "residual_peak_m_s2", 1),
)


def draw_parameters(samples, seed=2026):
    """`samples` rows of (payload_kg, ei1, ei2, damping_factor) from the stated distributions."""
    rng = np.random.default_rng(seed)
    payload = rng.uniform(0.0, 0.1, samples)
    ei = 1.0 * np.exp(0.05 * rng.standard_normal((samples, 2)))
    damping = rng.uniform(0.05, 0.15, samples)
    return np.column_stack([payload, ei, damping])


def runs_of(parameters, duration=5.0):
    """The `simulate_many` run of each row: the paper's spec with the row's EI and damping,
    the row's payload, the paper's torque."""
    base = flexarm.Model().params
    runs = []
    for payload_kg, ei1, ei2, damping_factor in parameters:
        spec = dict(base)
        spec["link"] = [dict(base["link"][0], ei=ei1), dict(base["link"][1], ei=ei2)]
        spec["damping"] = {"sqrt_stiffness_factor": damping_factor}
        runs.append({"spec": spec, "payload_kg": payload_kg, "duration": duration})
    return runs


def simulate_chunk(runs):
    """One Dask task: the metrics of `runs` on one core, a failed run as its message."""
    results = flexarm.simulate_many(runs, outputs="metrics", threads=1)
    return [str(r) if isinstance(r, flexarm.RunError) else r for r in results]


def sweep(client, runs, chunk_size=CHUNK_SIZE):
    """The metrics of every run, in the order of `runs`, computed on `client`'s workers in
    chunks of `chunk_size` runs."""
    chunks = [runs[k : k + chunk_size] for k in range(0, len(runs), chunk_size)]
    # pure=False: the chunks are distinct work, and Dask need not hash them for keys.
    futures = client.map(simulate_chunk, chunks, pure=False)
    return [metrics for chunk in client.gather(futures) for metrics in chunk]


def table(parameters, results):
    """One row per run: its parameters, then the metrics of METRICS (NaN for a failed run,
    whose message is the last column)."""
    header = [*PARAMETERS, *(column for column, _, _ in METRICS), "error"]
    rows = []
    for row, result in zip(parameters, results):
        if isinstance(result, str):
            rows.append([*row, *([float("nan")] * len(METRICS)), result])
        else:
            rows.append([*row, *(float(result[key][i]) for _, key, i in METRICS), ""])
    return header, rows


def write_table(path, header, rows):
    with open(path, "w", newline="") as file:
        writer = csv.writer(file)
        writer.writerow(header)
        for row in rows:
            writer.writerow([repr(float(v)) if isinstance(v, float) else v for v in row])


def write_figure(path, header, rows):
    """A histogram of link 2's residual RMS acceleration; False if matplotlib is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    column = header.index("a2_residual_rms_m_s2")
    values = np.array([row[column] for row in rows], dtype=float)
    values = values[np.isfinite(values)]
    figure, axes = plt.subplots(figsize=(6, 4))
    axes.hist(values, bins=40, color="#4477aa")
    axes.set_xlabel("link 2 end-point residual vibration, RMS of a2 after 2 s (m/s²)")
    axes.set_ylabel("runs")
    axes.set_title(f"{len(values)} runs: payload, EI and damping uncertain")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return True


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scheduler", help="address of a Dask scheduler (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--chunk-size", type=int, default=CHUNK_SIZE)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--duration", type=float, default=5.0, help="s (default 5)")
    parser.add_argument("--out", default="out/monte_carlo")
    args = parser.parse_args(argv)

    from dask.distributed import Client, LocalCluster

    parameters = draw_parameters(args.samples, args.seed)
    runs = runs_of(parameters, args.duration)
    if args.scheduler:
        cluster, client = None, Client(args.scheduler)
    else:
        # One thread per worker process: each task runs on one core.
        cluster = LocalCluster(
            n_workers=args.workers, threads_per_worker=1, dashboard_address=None
        )
        client = Client(cluster)
    try:
        start = time.perf_counter()
        results = sweep(client, runs, args.chunk_size)
        elapsed = time.perf_counter() - start
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

    header, rows = table(parameters, results)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / "monte_carlo.csv", header, rows)
    drew = write_figure(out / "residual_vibration.png", header, rows)
    failed = sum(1 for result in results if isinstance(result, str))
    print(
        f"{len(runs)} runs in {elapsed:.2f} s ({len(runs) / elapsed:.0f} runs/s), "
        f"{failed} failed; wrote {out / 'monte_carlo.csv'}"
        + (f" and {out / 'residual_vibration.png'}" if drew else "")
    )
    return header, rows, results


if __name__ == "__main__":
    main()
