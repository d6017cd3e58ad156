"""Sweeps: runs per second of `flexarm.simulate_many` on one core and on every core, and the
overhead of Dask's local cluster per task and per chunk of runs (benches/README.md, "Sweeps").

    python python/benches/sweeps.py            # both parts
    python python/benches/sweeps.py --local    # simulate_many only
    python python/benches/sweeps.py --dask     # the Dask part only

`--runs N` sets the number of paper runs of the first part (default 1000: 5 s at 1 ms, the
paper's torque, 2 modes per link, payloads spread over 0–0.1 kg). The second part maps
`--dask-runs` runs (default 400) over a LocalCluster of two single-threaded workers in chunks
of 1, 5, 20 and 100 runs (the example python/examples/monte_carlo.py's tasks), and times
empty tasks for the scheduler's own cost per task.

With `W` workers, `N` runs of `t_run` each (one core, from the first part) in chunks of `C`,
the wall time is `T = (N t_run + (N / C) o) / W`: the overhead per chunk is
`o = (W T − N t_run) / (N / C)`, per run `o / C`.
"""

import argparse
import os
import pathlib
import sys
import time

import numpy as np

import flexarm

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
import monte_carlo  # noqa: E402


def paper_runs(count):
    return [{"payload_kg": m} for m in np.linspace(0.0, 0.1, count)]


def seconds(call):
    start = time.perf_counter()
    result = call()
    return time.perf_counter() - start, result


def local(count):
    runs = paper_runs(count)
    flexarm.simulate_many(runs[:4], outputs="metrics")  # warm-up
    one, by_one = seconds(lambda: flexarm.simulate_many(runs, outputs="metrics", threads=1))
    cores = os.cpu_count()
    every, by_all = seconds(lambda: flexarm.simulate_many(runs, outputs="metrics"))
    sequential, by_loop = seconds(
        lambda: [flexarm.Model(**run).simulate() for run in runs[: min(count, 200)]]
    )
    sequential *= count / min(count, 200)
    identical = all(
        sorted(a) == sorted(b) and all(np.asarray(a[k]).tobytes() == np.asarray(b[k]).tobytes() for k in a)
        for a, b in zip(by_one, by_all)
    )
    last_rows = all(
        np.asarray(m["q_final"]).tobytes() == run["q"][-1].tobytes()
        for m, run in zip(by_all, by_loop)
    )
    print(f"{count} paper runs, metrics outputs")
    print(f"  simulate_many, threads=1:          {one:7.2f} s  {count / one:6.1f} runs/s  {1e3 * one / count:6.2f} ms/run")
    print(f"  simulate_many, threads=None ({cores}): {every:7.2f} s  {count / every:6.1f} runs/s  speed-up {one / every:.2f}x")
    print(f"  Model(...).simulate() loop (full): {sequential:7.2f} s  {count / sequential:6.1f} runs/s  (first 200, scaled)")
    print(f"  metrics identical for threads=1 and threads=None: {identical}")
    print(f"  final states identical to the Model.simulate loop: {last_rows}")
    return one / count


def dask_overheads(count, run_seconds):
    from dask.distributed import Client, LocalCluster

    workers = 2
    with LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            runs = monte_carlo.runs_of(monte_carlo.draw_parameters(count))
            client.gather(client.map(monte_carlo.simulate_chunk, [runs[:2]] * 4, pure=False))
            tasks = 2000
            empty, _ = seconds(lambda: client.gather(client.map(lambda k: k, range(tasks), pure=False)))
            print(f"Dask LocalCluster, {workers} workers x 1 thread")
            print(f"  empty tasks: {1e3 * empty / tasks:.3f} ms per task (wall, {tasks} tasks)")
            for chunk in (1, 5, 20, 100):
                wall, results = seconds(lambda: monte_carlo.sweep(client, runs, chunk))
                chunks = -(-count // chunk)
                overhead = (workers * wall - count * run_seconds) / chunks
                print(
                    f"  chunks of {chunk:3d}: {wall:6.2f} s for {count} runs, {count / wall:6.1f} runs/s; "
                    f"overhead {1e3 * overhead:7.2f} ms per chunk, {1e3 * overhead / chunk:6.3f} ms per run "
                    f"({100 * overhead / chunk / run_seconds:5.1f} % of a run)"
                )


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--local", action="store_true")
    parser.add_argument("--dask", action="store_true")
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--dask-runs", type=int, default=400)
    args = parser.parse_args()
    both = not (args.local or args.dask)
    if args.local or both:
        run_seconds = local(args.runs)
    else:
        run_seconds = local(100)
    if args.dask or both:
        dask_overheads(args.dask_runs, run_seconds)


if __name__ == "__main__":
    main()
