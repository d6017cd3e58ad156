#!/usr/bin/env python3
"""Mesh and time-step convergence of the finite-element reference (tables in README.md).

Runs the paper's bang-bang torque over [0, T] (default 2 s) one simulation at a time and
prints, for each refinement, the largest difference of theta1, theta2, v1, v2 over the
1 ms samples against the next finer run; for theta2 also outside the 10 ms that follow
each jump of the torque (t = 0, 1, 2 s), where a fast local transient of link 1's tip
slope needs the finest steps.

Usage: python validate/reference/convergence.py [--payload KG] [--duration S]
"""

import argparse

import numpy as np

import fe_reference as fr


def run(p, profile, duration, n, step, ea=1e7, beta=1e-4, rho_inf=0.9, newton_tol=None):
    arm = fr.Arm(p, n, beta, ea)
    rows, wall = fr.simulate(arm, profile, duration, step, rho_inf=rho_inf, newton_tol=newton_tol)
    return np.array(rows), wall


def window_mask(t, profile, duration, window=0.01):
    """True for samples outside the `window` seconds after each torque jump (and after t = 0)."""
    keep = np.ones_like(t, dtype=bool)
    for b in [0.0] + fr.torque_breaks(profile, duration):
        keep &= ~((t > b) & (t <= b + window + 1e-12))
    return keep


def table(title, label, runs, keep):
    print(f"\n{title}\n")
    print(f"| {label} | theta1 (rad) | theta2 (rad) | theta2 outside jumps (rad) | v1 (m) | v2 (m) | wall (s) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for (name, a, w), (name_b, b, _) in zip(runs[:-1], runs[1:]):
        d = np.max(np.abs(a[:, 1:5] - b[:, 1:5]), axis=0)
        d2 = np.max(np.abs(a[keep, 2] - b[keep, 2]))
        print(f"| {name} vs {name_b} | {d[0]:.1e} | {d[1]:.1e} | {d2:.1e} | {d[2]:.1e} | {d[3]:.1e} | {w:.1f} |")
    name, _, w = runs[-1]
    print(f"| {name} | | | | | | {w:.1f} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--payload", type=float, default=0.0)
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--elements", type=int, default=16, help="mesh of the time-step study")
    ap.add_argument("--step", type=float, default=6.25e-5, help="step of the mesh study")
    ap.add_argument("--only", choices=["mesh", "step", "other"], default=None)
    args = ap.parse_args()
    p = fr.load_parameters(fr.DEFAULT_SPEC, args.payload)
    profile = fr.load_torque(fr.DEFAULT_EXPERIMENT)
    T = args.duration
    keep = window_mask(np.arange(int(round(T * 1000)) + 1) * 1e-3, profile, T)
    print(f"payload {args.payload} kg, paper's bang-bang torque, [0, {T}] s, beta = 1e-4 s, EA = 1e7 N")

    if args.only in (None, "mesh"):
        runs = []
        for n in (4, 8, 16, 32):
            r, w = run(p, profile, T, n, args.step)
            runs.append((f"n={n}", r, w))
        table(f"Mesh (elements per link), h = {args.step} s", "mesh", runs, keep)

    if args.only in (None, "step"):
        runs = []
        for h in (5e-4, 2.5e-4, 1.25e-4, 6.25e-5, 3.125e-5):
            r, w = run(p, profile, T, args.elements, h)
            runs.append((f"h={h:g}", r, w))
        table(f"Time step, n = {args.elements}", "step", runs, keep)

    if args.only in (None, "other"):
        n, h = args.elements, args.step
        base, wb = run(p, profile, T, n, h)
        variants = [
            ("EA = 1e8 N, n = 32", dict(ea=1e8, n=32)),
            ("EA = 1e6 N", dict(ea=1e6)),
            ("spectral radius 0.6", dict(rho_inf=0.6)),
            ("Newton tolerance 1e-3 N", dict(newton_tol=1e-3)),
        ]
        print(f"\nOther parameters against n = {n}, h = {h} s, EA = 1e7 N, spectral radius 0.9, Newton tolerance 1e-5 N\n")
        print("| variant | theta1 (rad) | theta2 (rad) | theta2 outside jumps (rad) | v1 (m) | v2 (m) |")
        print("|---|---:|---:|---:|---:|---:|")
        for name, kw in variants:
            kw = dict(kw)
            r, _ = run(p, profile, T, kw.pop("n", n), h, **kw)
            d = np.max(np.abs(r[:, 1:5] - base[:, 1:5]), axis=0)
            d2 = np.max(np.abs(r[keep, 2] - base[keep, 2]))
            print(f"| {name} | {d[0]:.1e} | {d[1]:.1e} | {d2:.1e} | {d[2]:.1e} | {d[3]:.1e} |")


if __name__ == "__main__":
    main()
