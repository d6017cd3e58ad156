"""Per-call cost of the package against the Rust calls it wraps (benches/README.md measures
those with criterion): `Model.acceleration` at the state of `benches::representative_state`,
one state per call and a batch of 1000 per call, and 5 s runs of `Model.simulate` (the
paper's torque, and a Python PD controller called at every step).

Run it: `python python/benches/overhead.py` (after `pip install ./python`); then, for the
Rust side on the same machine, `cargo bench -p benches --bench dynamics -- acceleration/generated`
and `cargo bench -p benches --bench runs -- run_5s` (which also runs the numeric runs).
"""

import timeit

import numpy as np

import flexarm


def representative_state(dof):
    """`benches::representative_state`: θ = (0.7, −0.4), θ̇ = (1.3, −0.9), modal coordinates
    and rates of a few thousandths and hundredths."""
    i = np.arange(dof)
    sign = np.where(i % 2 == 0, 1.0, -1.0)
    q = 2e-3 * (1.0 + i) * sign
    qd = -5e-2 * (1.0 + 0.5 * i) * sign
    q[:2], qd[:2] = [0.7, -0.4], [1.3, -0.9]
    return q, qd


def median_seconds(call, number, repeat=15):
    """The median over `repeat` timings of `number` calls, per call."""
    return float(np.median(timeit.repeat(call, number=number, repeat=repeat))) / number


def main():
    print("modes  acceleration/call  acceleration/state (batch 1000)  simulate 5 s  simulate 5 s, Python PD")
    for modes in (1, 2, 3):
        model = flexarm.Model(modes_per_link=modes)
        q, qd = representative_state(model.dof)
        tau = np.array([0.2, 0.2])
        batch_q, batch_qd = np.tile(q, (1000, 1)), np.tile(qd, (1000, 1))
        single = median_seconds(lambda: model.acceleration(q, qd, tau), number=2000)
        batched = median_seconds(lambda: model.acceleration(batch_q, batch_qd, tau), number=20) / 1000
        step = 1e-3 if modes < 3 else 5e-4
        run = median_seconds(lambda: model.simulate(duration=5.0, step=step), number=1, repeat=7)

        def pd(t, q, qd):
            return -2.0 * q[:2] - 0.2 * qd[:2]

        controlled = median_seconds(
            lambda: model.simulate(duration=5.0, step=step, torque=pd), number=1, repeat=5
        )
        print(
            f"{modes:>5}  {single * 1e9:>14.0f} ns  {batched * 1e9:>26.0f} ns"
            f"  {run * 1e3:>9.2f} ms  {controlled * 1e3:>18.1f} ms  (step {step * 1e3:g} ms)"
        )


if __name__ == "__main__":
    main()
