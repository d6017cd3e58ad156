"""LQR on the linearised arm: move the hubs from rest at Q = 0 to θ = (0.6, -0.4) rad with the
links straight, under a discrete-time LQR designed on the model linearised at the target.

The arm moves in the horizontal plane (no gravity), so every θ with q = 0 is an equilibrium
with τ = 0. There the bias h(Q, Q̇) is quadratic in Q̇ and vanishes with its derivatives, so
eq. 27 linearises exactly to

    M(Q*) δQ̈ + D δQ̇ + K δQ = B δτ,   B τ = [G1 τ1, G2 τ2, 0, …],

i.e. ẋ = A x + B_c u with x = (Q − Q*, Q̇), A = [[0, I], [−M⁻¹K, −M⁻¹D]],
B_c = [[0], [M⁻¹ B]]. The torque is held over each step of `Model.simulate` (1 ms), so the
controller is designed on the zero-order-hold discretisation of (A, B_c) at that step.

Run it: `python python/examples/lqr.py` (after `pip install ./python scipy`).
"""

import numpy as np
from scipy.linalg import solve_discrete_are
from scipy.signal import cont2discrete

import flexarm

TARGET = np.array([0.6, -0.4])
STEP = 1e-3


def linearised_at_rest(model, theta):
    """(A, B) of the arm linearised at rest at θ = `theta`, q = 0 (see the module doc)."""
    dof = model.dof
    q = np.zeros(dof)
    q[:2] = theta
    mass = model.mass_matrix(q)
    input_matrix = np.zeros((dof, 2))
    input_matrix[[0, 1], [0, 1]] = model.params["hub"]["gear_ratio"]
    a = np.block(
        [
            [np.zeros((dof, dof)), np.eye(dof)],
            [-np.linalg.solve(mass, model.stiffness), -np.linalg.solve(mass, model.damping)],
        ]
    )
    b = np.vstack([np.zeros((dof, 2)), np.linalg.solve(mass, input_matrix)])
    return a, b


def lqr_gain(a, b, step, state_weight, input_weight):
    """The discrete LQR gain K (u_k = −K x_k) for (A, B) held over `step` (zero-order hold)."""
    ad, bd, *_ = cont2discrete((a, b, np.eye(len(a)), np.zeros((len(a), 2))), step, method="zoh")
    p = solve_discrete_are(ad, bd, state_weight, input_weight)
    return np.linalg.solve(input_weight + bd.T @ p @ bd, bd.T @ p @ ad)


def design(model, target=TARGET, step=STEP):
    """The LQR gain for the move to `target`: hub-angle errors weighted 10 /rad², hub rates
    1 /(rad/s)², torques 1 /(N m)²; the modal coordinates are left unweighted (their own
    damping makes them detectable), so the controller spends its torque on the hubs."""
    dof = model.dof
    a, b = linearised_at_rest(model, target)
    weights = np.zeros(2 * dof)
    weights[:2] = 10.0
    weights[dof : dof + 2] = 1.0
    return lqr_gain(a, b, step, np.diag(weights), np.eye(2))


def closed_loop(model, gain, target=TARGET, duration=5.0, step=STEP):
    """The run from rest at Q = 0 under u = −K (Q − Q*, Q̇), sampled at each step."""
    setpoint = np.zeros(model.dof)
    setpoint[:2] = target

    def controller(t, q, qd):
        return -gain @ np.concatenate([q - setpoint, qd])

    return model.simulate(duration=duration, step=step, torque=controller)


def settling_time(run, target=TARGET, band=0.02):
    """The first time after which both hub angles stay within `band` of the move (2 %)."""
    error = np.abs(run["q"][:, :2] - target) / np.abs(target)
    outside = np.flatnonzero(np.any(error > band, axis=1))
    return run["t"][outside[-1] + 1] if len(outside) else 0.0


if __name__ == "__main__":
    model = flexarm.Model(payload_kg=0.05)
    gain = design(model)
    run = closed_loop(model, gain)
    print(f"LQR gain K: shape {gain.shape}")
    print(f"θ(5 s) = {run['q'][-1, :2]} rad (target {TARGET})")
    print(f"2 % settling time: {settling_time(run):.3f} s")
    print(f"peak torques: {np.max(np.abs(run['tau']), axis=0)} N m")
