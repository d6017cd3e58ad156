"""SciPy's solve_ivp on the model of the work-precision study (benches/README.md
"Integrators"): the paper's manoeuvre with 2 and 3 modes per link in the physical and hinged
bases, the right-hand side ``(Q̇, Q̈)`` from ``flexarm.Model.acceleration`` and, for the
implicit methods, the exact Jacobian from ``Model.linearise`` at the state. The bang-bang
torque's switches at 1 s and 2 s are segment ends, as in the Rust runs; the samples are the
same 1 ms grid (``t_eval``, dense output). Errors are against the Rust DOP853 reference at
``rtol = atol = 1e-13`` that ``cargo run --release -p benches --example work_precision``
writes.

    python benches/work_precision_scipy.py [REFERENCE_DIR]
"""

import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

import flexarm

REFERENCE_DIR = sys.argv[1] if len(sys.argv) > 1 else "target/work_precision"
SWITCHES = [0.0, 1.0, 2.0, 5.0]
TORQUES = [(0.2, 0.2), (-0.2, -0.2), (0.0, 0.0)]


def run(model, method, tol):
    y = np.zeros(2 * DOF)
    thetas = []
    for (start, end), tau in zip(zip(SWITCHES[:-1], SWITCHES[1:]), TORQUES):
        tau = np.array(tau)

        def rate(t, x, tau=tau):
            return np.concatenate([x[DOF:], model.acceleration(x[:DOF], x[DOF:], tau)])

        def jacobian(t, x, tau=tau):
            a, _, _, _ = model.linearise(q=x[:DOF], qd=x[DOF:], tau=tau)
            return a

        samples = np.arange(round(start * 1000), round(end * 1000) + 1) / 1000.0
        extra = {"jac": jacobian} if method in ("Radau", "LSODA") else {}
        solution = solve_ivp(
            rate, (start, end), y, method=method, t_eval=samples, rtol=tol, atol=tol, **extra
        )
        if not solution.success:
            raise RuntimeError(solution.message)
        keep = solution.y[:2, :] if start == 0.0 else solution.y[:2, 1:]
        thetas.append(keep.T)
        y = solution.y[:, -1]
    return np.vstack(thetas)


for basis in ["physical", "hinged"]:
    for modes in [2, 3]:
        DOF = 2 + 2 * modes
        model = flexarm.Model(payload_kg=0.0, modes_per_link=modes, tip_loads=basis)
        reference = np.loadtxt(
            f"{REFERENCE_DIR}/reference_{basis}_{modes}.csv", delimiter=",", skiprows=1
        )[:, 1:]
        for method in ["RK45", "DOP853", "Radau", "LSODA"]:
            for tol in [10.0 ** (-3.0 - 0.5 * j) for j in range(15)]:  # 1e-3 to 1e-10
                # The fastest of repeated runs, at least two and until 300 ms are spent, as
                # the Rust study times its runs.
                seconds, spent, repeats = float("inf"), 0.0, 0
                try:
                    while repeats < 2 or spent < 0.3:
                        start = time.perf_counter()
                        theta = run(model, method, tol)
                        elapsed = time.perf_counter() - start
                        seconds, spent, repeats = min(seconds, elapsed), spent + elapsed, repeats + 1
                except Exception as error:  # noqa: BLE001 (a failed run is a result)
                    print(f"<!-- {basis} {modes} {method} {tol:.0e}: {error} -->")
                    continue
                errors = np.abs(theta - reference).max(axis=1)
                print(
                    f"| {basis} | {modes} | scipy {method} | tol = {tol:.1e} | "
                    f"{errors[-1]:.2e} | {errors.max():.2e} | {seconds * 1e3:.1f} |",
                    flush=True,
                )
