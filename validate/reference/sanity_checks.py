#!/usr/bin/env python3
"""Sanity checks of the finite-element reference (results quoted in README.md).

  frequencies  lowest natural frequencies about rest, hubs free and hubs clamped, for
               several meshes and axial stiffnesses, against the exact frequencies of the
               continuous arm (docs/ACCURACY.md, `flexarm exact`)
  rigid        the arm with EI multiplied by 1e4 under the paper's torque, against the rigid
               two-link arm with the same masses and inertias, integrated here with scipy

Usage: python validate/reference/sanity_checks.py frequencies|rigid [--payload KG]
"""

import argparse
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

import fe_reference as fr

# docs/ACCURACY.md, theta2 = 0: the four lowest frequencies of the continuous arm, Hz.
EXACT = {
    0.0: {"free": [2.832038, 6.032308, 22.304767, 31.815035],
          "clamped": [0.624861, 3.035498, 6.237524, 31.786899]},
    0.1: {"free": [2.824524, 3.671205, 22.282471, 23.640117],
          "clamped": [0.515568, 2.242394, 4.495763, 23.615742]},
}


def frequencies(arm, count, drop):
    f, _ = arm.mbs.ComputeODE2Eigenvalues(convert2Frequencies=True, useAbsoluteValues=True)
    f = np.sort(np.asarray(f))
    return f[drop:drop + count]


def check_frequencies(payload, meshes, eas, element):
    p = fr.load_parameters(fr.DEFAULT_SPEC, payload)
    exact = EXACT.get(payload)
    for hubs, lock, drop in (("free", False, 2), ("clamped", True, 0)):
        print(f"\nhubs {hubs}, payload {payload} kg, element {element}")
        if exact:
            print("exact (Hz):", "  ".join(f"{x:.6f}" for x in exact[hubs]))
        for ea in eas:
            for n in meshes:
                arm = fr.Arm(p, n, 0.0, ea, element, lock_joints=lock)
                f = frequencies(arm, 4, drop)
                line = f"EA={ea:.0e} n={n:2d}: " + "  ".join(f"{x:.6f}" for x in f)
                if exact:
                    line += "   rel.err " + "  ".join(f"{(a - b) / b:+.1e}" for a, b in zip(f, exact[hubs]))
                print(line)


def rigid_arm(p, profile, duration):
    """theta1, theta2 of the rigid two-link arm (MODEL.md's bodies with v = 0) at 1 ms."""
    J1, J2 = p["J_h"]
    g1, g2 = p["gear"]
    l1, l2 = p["length"]
    m1, m2 = p["rho"][0] * l1, p["rho"][1] * l2
    Mh2, Mp, Jp = p["M_h2"], p["M_p"], p["J_p"]
    # Inertia of everything beyond joint 2 about joint 2, and its first moment along link 2.
    I2 = J2 + m2 * l2 ** 2 / 3 + Mp * l2 ** 2 + Jp
    a = (m2 * l2 / 2 + Mp * l2) * l1
    I1 = J1 + m1 * l1 ** 2 / 3 + (Mh2 + m2 + Mp) * l1 ** 2

    def rhs(t, y):
        th1, th2, w1, w2 = y
        c, s = np.cos(th2), np.sin(th2)
        M = np.array([[I1 + I2 + 2 * a * c, I2 + a * c], [I2 + a * c, I2]])
        h = np.array([-a * s * (2 * w1 * w2 + w2 ** 2), a * s * w1 ** 2])
        tau = fr.torque_at(profile, t)
        acc = np.linalg.solve(M, np.array([g1 * tau[0], g2 * tau[1]]) - h)
        return [w1, w2, acc[0], acc[1]]

    t_out = np.arange(0, int(round(duration * 1000)) + 1) * 1e-3
    breaks = [0.0]
    if profile["kind"] == "bang_bang":
        breaks += [b for b in (profile["width"], 2 * profile["width"]) if b < duration]
    breaks.append(duration)
    y = np.zeros(4)
    out = []
    for t0, t1 in zip(breaks[:-1], breaks[1:]):
        sel = t_out[(t_out >= t0 - 1e-12) & (t_out <= t1 + 1e-12)]
        # integrate each piece of constant torque separately, torque sampled inside it
        sol = solve_ivp(lambda t, y: rhs(min(max(t, t0 + 1e-9), t1 - 1e-9), y), (t0, t1), y,
                        t_eval=sel, rtol=1e-11, atol=1e-13, method="DOP853")
        y = sol.y[:, -1]
        for k, t in enumerate(sol.t):
            if out and abs(out[-1][0] - t) < 1e-12:
                continue
            out.append([t, sol.y[0, k], sol.y[1, k]])
    return np.array(out)


def check_rigid(payload, duration, n, step, ei_scale, ea, newton_tol):
    p = fr.load_parameters(fr.DEFAULT_SPEC, payload, ei_scale=ei_scale)
    profile = fr.load_torque(fr.DEFAULT_EXPERIMENT)
    ref = rigid_arm(p, profile, duration)
    arm = fr.Arm(p, n, 1e-4, ea)
    wall = time.perf_counter()
    rows, _ = fr.simulate(arm, profile, duration, step, newton_tol=newton_tol)
    wall = time.perf_counter() - wall
    fe = np.array(rows)
    d1 = np.max(np.abs(fe[:, 1] - ref[:, 1]))
    d2 = np.max(np.abs(fe[:, 2] - ref[:, 2]))
    print(f"payload {payload} kg, EI x {ei_scale:g}, EA = {ea:g} N, n={n}, h={step}: "
          f"max|theta1 - rigid| = {d1:.2e} rad, max|theta2 - rigid| = {d2:.2e} rad "
          f"(rigid theta1(2 s) = {ref[2000, 1]:.6f}, theta2(2 s) = {ref[2000, 2]:.6f}; "
          f"max|v1| = {np.max(np.abs(fe[:, 3])):.1e} m) [{wall:.1f} s]")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("check", choices=["frequencies", "rigid"])
    ap.add_argument("--payload", type=float, default=0.0)
    ap.add_argument("--element", choices=["ancf"], default="ancf")
    ap.add_argument("--duration", type=float, default=5.0)
    args = ap.parse_args()
    if args.check == "frequencies":
        check_frequencies(args.payload, [4, 8, 16], [1e7], args.element)
        check_frequencies(args.payload, [8], [1e6, 1e8], args.element)
    else:
        for ei_scale, ea, tol in ((1.0, 1e6, 1e-6), (1e2, 1e6, 1e-6), (1e4, 1e6, 1e-6)):
            check_rigid(args.payload, args.duration, 4, 2.5e-4, ei_scale, ea, tol)


if __name__ == "__main__":
    sys.exit(main())
