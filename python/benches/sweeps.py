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

With `W` workers and `N / C` chunks, the wall time `T` of the sweep and the time `Σ compute`
its tasks spent in `simulate_many` (timed inside the workers, under the same load) give the
overhead per chunk `o = (W T − Σ compute) / (N / C)`, per run `o / C`.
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


def cpu_seconds(call):
    """Wall time, CPU time of the process (all threads) and of the calling thread alone (the
    part under the GIL: reading the dicts, building the results), and the result."""
    wall, process, thread = time.perf_counter(), time.process_time(), time.thread_time()
    result = call()
    return (
        time.perf_counter() - wall,
        time.process_time() - process,
        time.thread_time() - thread,
        result,
    )


def local(count, blocks=5):
    """simulate_many on one core and on every core over `count` paper runs, in `blocks`
    blocks timed alternately (one core, then every core), so that a change of the machine's
    load during the measurement falls on both alike."""
    runs = paper_runs(count)
    flexarm.simulate_many(runs[:4], outputs="metrics")  # warm-up
    cores = os.cpu_count()
    one = every = cpu_one = cpu_every = serial = 0.0
    by_one, by_all, ratios = [], [], []
    size = -(-count // blocks)
    for block in (runs[k : k + size] for k in range(0, count, size)):
        t1, c1, _, r1 = cpu_seconds(lambda: flexarm.simulate_many(block, outputs="metrics", threads=1))
        t2, c2, s2, r2 = cpu_seconds(lambda: flexarm.simulate_many(block, outputs="metrics"))
        one, every = one + t1, every + t2
        cpu_one, cpu_every, serial = cpu_one + c1, cpu_every + c2, serial + s2
        by_one += r1
        by_all += r2
        ratios.append(t1 / t2)
    checked = min(count, 100)
    build, _ = seconds(lambda: [flexarm.Model(**run) for run in runs[:checked]])
    sequential, by_loop = seconds(lambda: [flexarm.Model(**run).simulate() for run in runs[:checked]])
    identical = all(
        sorted(a) == sorted(b) and all(np.asarray(a[k]).tobytes() == np.asarray(b[k]).tobytes() for k in a)
        for a, b in zip(by_one, by_all)
    )
    last_rows = all(
        np.asarray(m["q_final"]).tobytes() == run["q"][-1].tobytes()
        for m, run in zip(by_all, by_loop)
    )
    print(f"{count} paper runs, metrics outputs, {len(ratios)} blocks timed alternately")
    print(f"  simulate_many, threads=1:          {one:7.2f} s  {count / one:6.1f} runs/s  {1e3 * one / count:6.2f} ms/run")
    print(f"  simulate_many, threads=None ({cores}): {every:7.2f} s  {count / every:6.1f} runs/s  speed-up {one / every:.2f}x")
    print(f"    speed-up per block: {', '.join(f'{r:.2f}' for r in ratios)}")
    # On an idle machine: the serial part once, the rest shared by the cores.
    idle = cpu_one / (serial + (cpu_every - serial) / cores)
    print(
        f"  CPU time: {1e3 * cpu_one / count:.2f} ms/run on one thread, {1e3 * cpu_every / count:.2f} ms/run "
        f"on {cores} ({1e3 * serial / count:.3f} ms/run under the GIL): speed-up on an idle machine {idle:.2f}x"
    )
    print(f"  Model(...).simulate() loop (full): {1e3 * sequential / checked:6.2f} ms/run (first {checked})")
    print(f"  of which Model(...) alone:         {1e3 * build / checked:6.2f} ms/model")
    print(f"  metrics identical for threads=1 and threads=None: {identical}")
    print(f"  final states identical to the Model.simulate loop: {last_rows}")
    print(f"  load average after: {os.getloadavg()[0]:.1f}")
    return one / count


def timed_chunk(runs):
    """A task of the example, with the time its runs took inside the worker."""
    start = time.perf_counter()
    results = monte_carlo.simulate_chunk(runs)
    return time.perf_counter() - start, results


def dask_overheads(count):
    """Dask's cost around the runs: the wall time of the sweep on `W` workers against the
    time its tasks spent in `simulate_many` (measured inside the workers, under the same
    load): `o = (W T − Σ compute) / chunks` per chunk, which also counts the workers' idle
    time at the end of the sweep."""
    from dask.distributed import Client, LocalCluster

    workers = 2
    with LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            runs = monte_carlo.runs_of(monte_carlo.draw_parameters(count))
            client.gather(client.map(timed_chunk, [runs[:2]] * 4, pure=False))  # warm-up
            tasks = 1000
            empty, _ = seconds(lambda: client.gather(client.map(lambda k: k, range(tasks), pure=False)))
            local, expected = seconds(
                lambda: flexarm.simulate_many(runs, outputs="metrics", threads=workers)
            )
            print(f"Dask LocalCluster, {workers} workers x 1 thread, {count} Monte Carlo runs")
            print(f"  empty tasks: {1e3 * empty / tasks:.3f} ms of wall time per task ({tasks} tasks)")
            print(f"  simulate_many(threads={workers}) in this process: {local:6.2f} s, {count / local:6.1f} runs/s")
            for chunk in (1, 5, 20, 100):
                chunks = [runs[k : k + chunk] for k in range(0, count, chunk)]
                wall, timed = seconds(
                    lambda: client.gather(client.map(timed_chunk, chunks, pure=False))
                )
                compute = sum(elapsed for elapsed, _ in timed)
                results = [result for _, chunk_results in timed for result in chunk_results]
                same = all(
                    np.asarray(a[k]).tobytes() == np.asarray(b[k]).tobytes()
                    for a, b in zip(results, expected)
                    for k in b
                )
                overhead = (workers * wall - compute) / len(chunks)
                per_run = compute / count
                print(
                    f"  chunks of {chunk:3d}: {wall:6.2f} s, {count / wall:6.1f} runs/s, "
                    f"{1e3 * per_run:6.2f} ms per run in the workers; overhead "
                    f"{1e3 * overhead:7.2f} ms per chunk, {1e3 * overhead / chunk:6.3f} ms per run "
                    f"({100 * overhead / chunk / per_run:5.1f} % of a run); bits as simulate_many: {same}"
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
        local(args.runs)
    if args.dask or both:
        dask_overheads(args.dask_runs)


if __name__ == "__main__":
    main()
