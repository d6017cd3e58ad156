#!/usr/bin/env python3
"""Geometrically exact finite-element reference of the two-link flexible arm.

The arm of docs/MODEL.md (Ahmad & Mohamed, Table I) built in Exudyn from nonlinear
planar beam elements, independent of the assumed modes. See validate/reference/README.md.

Bodies (names as in MODEL.md's kinetic energy table):

- hub 1: a rigid body (inertia J_h1) on a revolute joint to the ground at the origin;
  link 1 is clamped to it at its root. tau1 acts on hub 1, its reaction on the ground.
- motor 2: its stator, a point mass M_h2 fixed to link 1's tip; its rotor, hub 2, a rigid
  body (inertia J_h2, no mass) on a revolute joint at link 1's tip, to which link 2 is
  clamped. tau2 acts on hub 2 and its reaction on link 1's tip.
- payload: a point mass M_p at link 2's tip, or, if J_p > 0, a rigid body (M_p, J_p)
  clamped to link 2's tip.
- links: Euler-Bernoulli beams (rho, EI, length), large axial stiffness EA, Kelvin-Voigt
  bending damping: bending moment EI (kappa + beta dkappa/dt).

Outputs, one row per sample (default every 1 ms):
  t       s    time
  theta1  rad  absolute angle of hub 1
  theta2  rad  angle of hub 2 relative to the tangent of link 1 at its tip
  v1      m    transverse tip deflection of link 1 in hub 1's frame
  v2      m    transverse tip deflection of link 2 in hub 2's frame
and with --axial-force also
  N1      N    axial force of link 1 at the midpoint of its last element (tension > 0)
  N2      N    axial force of link 2 at the midpoint of its first element (tension > 0)
"""

import argparse
import json
import math
import pathlib
import sys
import time
import tomllib

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (
    LoadTorqueVector,
    MarkerBodyPosition,
    MarkerBodyRigid,
    NodePoint2D,
    NodePoint2DSlope1,
    NodeRigidBody2D,
    ObjectANCFCable2D,
    ObjectGround,
    ObjectJointGeneric,
    ObjectJointRevolute2D,
    ObjectMassPoint2D,
    ObjectRigidBody2D,
    VObjectANCFCable2D,
    VObjectGround,
    VObjectJointGeneric,
    VObjectJointRevolute2D,
    VObjectMassPoint2D,
    VObjectRigidBody2D,
)

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent.parent
DEFAULT_SPEC = REPO / "model_spec" / "specs" / "paper.toml"
DEFAULT_EXPERIMENT = REPO / "model_spec" / "experiments" / "paper_payload_sweep.toml"

OVT = exu.OutputVariableType
SHOW_HINTS = False
VERBOSE = 0


# ---------------------------------------------------------------------------------------------
# Parameters and torque
# ---------------------------------------------------------------------------------------------


def load_parameters(spec_path, payload_kg=None, payload_inertia=None, ei_scale=1.0):
    """Table I parameters from a model_spec TOML file (docs/MODEL.md units, SI)."""
    with open(spec_path, "rb") as f:
        spec = tomllib.load(f)
    links = spec["link"]
    if len(links) != 2:
        raise ValueError("the spec must have exactly two [[link]] tables")
    hub = spec["hub"]
    gear = hub.get("gear_ratio", [1.0, 1.0])
    payload = spec.get("payload", {})
    if "gravity" in spec and spec["gravity"].get("acceleration", 0.0) != 0.0:
        raise ValueError("the reference models the horizontal arm only (no [gravity])")
    p = {
        "rho": [float(l["rho"]) for l in links],
        "ei": [float(l["ei"]) * ei_scale for l in links],
        "length": [float(l["length"]) for l in links],
        "J_h": [float(x) for x in hub["inertia"]],
        "gear": [float(x) for x in gear],
        "M_h2": float(hub.get("motor2_mass", 0.0)),
        "M_p": float(payload.get("mass", 0.0)),
        "J_p": float(payload.get("inertia", 0.0)),
    }
    if payload_kg is not None:
        p["M_p"] = float(payload_kg)
    if payload_inertia is not None:
        p["J_p"] = float(payload_inertia)
    return p


def load_torque(experiment_path):
    """The torque profile of an experiment file; bang_bang, step and zero are supported."""
    with open(experiment_path, "rb") as f:
        exp = tomllib.load(f)
    tq = exp["torque"]
    kind = tq["kind"]
    if kind == "bang_bang":
        return {"kind": kind, "amplitude": [float(a) for a in tq["amplitude"]],
                "width": float(tq["width"])}
    if kind == "step":
        return {"kind": kind, "amplitude": [float(a) for a in tq["amplitude"]]}
    if kind == "zero":
        return {"kind": kind}
    raise ValueError(f"torque kind {kind!r} is not supported by the reference")


def torque_at(profile, t):
    """[tau1, tau2] at time t, N m: exactly model_spec's Torque::at."""
    kind = profile["kind"]
    if kind == "bang_bang":
        a, w = profile["amplitude"], profile["width"]
        if t < 0.0 or t >= 2.0 * w:
            return [0.0, 0.0]
        if t < w:
            return [a[0], a[1]]
        return [-a[0], -a[1]]
    if kind == "step":
        return list(profile["amplitude"]) if t >= 0.0 else [0.0, 0.0]
    return [0.0, 0.0]


# ---------------------------------------------------------------------------------------------
# Model
# ---------------------------------------------------------------------------------------------


class Link:
    """One link as a chain of beam elements along the x axis of its reference frame."""

    def __init__(self, mbs, element, x0, length, rho, ei, n_el, ea, beta, reduced=0,
                 beta_axial=0.0):
        self.element = element
        self.length = length
        self.n_el = n_el
        self.le = length / n_el
        self.x0 = x0
        self.elements = []
        self.nodes = []
        if element == "ancf":
            # NodePoint2DSlope1: [x, y, dx/ds, dy/ds]; cubic Hermite interpolation.
            for k in range(n_el + 1):
                self.nodes.append(mbs.AddNode(NodePoint2DSlope1(
                    referenceCoordinates=[x0 + k * self.le, 0.0, 1.0, 0.0])))
            for e in range(n_el):
                self.elements.append(mbs.AddObject(ObjectANCFCable2D(
                    nodeNumbers=[self.nodes[e], self.nodes[e + 1]],
                    length=self.le, massPerLength=rho, bendingStiffness=ei,
                    axialStiffness=ea, bendingDamping=beta * ei,
                    axialDamping=beta_axial * ea,
                    useReducedOrderIntegration=reduced,
                    visualization=VObjectANCFCable2D(show=False))))
            self.root_local = [0.0, 0.0, 0.0]
            self.tip_local = [self.le, 0.0, 0.0]
            self.mid_local = [0.5 * self.le, 0.0, 0.0]
        else:
            raise ValueError(f"unknown element {element!r}")

    @property
    def root_node(self):
        return self.nodes[0]

    @property
    def tip_node(self):
        return self.nodes[-1]

    def tip_position(self, mbs):
        return np.asarray(mbs.GetNodeOutput(self.tip_node, OVT.Position))[:2]

    def tip_tangent_angle(self, mbs, reference_angle):
        """Absolute angle of the beam's tangent at its tip, unwrapped near reference_angle."""
        q = np.asarray(mbs.GetNodeOutput(self.tip_node, OVT.Coordinates))
        sx, sy = 1.0 + q[2], q[3]  # the slope vector r' at the tip node
        c, s = math.cos(reference_angle), math.sin(reference_angle)
        return reference_angle + math.atan2(-s * sx + c * sy, c * sx + s * sy)

    def axial_force(self, mbs, index):
        """Axial force at the midpoint of element `index` (tension positive)."""
        f = mbs.GetObjectOutputBody(self.elements[index], OVT.ForceLocal,
                                    localPosition=self.mid_local)
        return float(np.atleast_1d(f)[0])


class Arm:
    def __init__(self, p, n_el, beta, ea, element="ancf", lock_joints=False, reduced=0,
                 beta_axial=0.0):
        self.p = p
        self.ea = ea
        self.SC = exu.SystemContainer()
        mbs = self.SC.AddSystem()
        self.mbs = mbs
        l1, l2 = p["length"]

        ground = mbs.AddObject(ObjectGround(visualization=VObjectGround(show=False)))

        # Hub 1 at the origin; its mass is irrelevant (the joint holds it), 1 kg keeps M regular.
        self.n_hub1 = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0.0, 0.0, 0.0]))
        self.o_hub1 = mbs.AddObject(ObjectRigidBody2D(
            nodeNumber=self.n_hub1, mass=1.0, inertia=p["J_h"][0],
            visualization=VObjectRigidBody2D(show=False)))
        m_ground = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0, 0, 0]))
        m_hub1_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.o_hub1, localPosition=[0, 0, 0]))
        m_hub1 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.o_hub1, localPosition=[0, 0, 0]))
        mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[m_ground, m_hub1_pos],
                                            visualization=VObjectJointRevolute2D(show=False)))

        self.link1 = Link(mbs, element, 0.0, l1, p["rho"][0], p["ei"][0], n_el, ea, beta, reduced, beta_axial)
        self.link2 = Link(mbs, element, l1, l2, p["rho"][1], p["ei"][1], n_el, ea, beta, reduced, beta_axial)

        def clamp(m_body, link, which):
            if which == "root":
                obj, loc = link.elements[0], link.root_local
            else:
                obj, loc = link.elements[-1], link.tip_local
            m_link = mbs.AddMarker(MarkerBodyRigid(bodyNumber=obj, localPosition=loc))
            mbs.AddObject(ObjectJointGeneric(markerNumbers=[m_body, m_link],
                                             constrainedAxes=[1, 1, 0, 0, 0, 1],
                                             visualization=VObjectJointGeneric(show=False)))
            return m_link

        clamp(m_hub1, self.link1, "root")

        # Motor 2: stator mass at link 1's tip node; rotor (hub 2) on a revolute joint there.
        if p["M_h2"] > 0.0:
            mbs.AddObject(ObjectMassPoint2D(nodeNumber=self.link1.tip_node, mass=p["M_h2"],
                                            visualization=VObjectMassPoint2D(show=False)))
        self.n_hub2 = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[l1, 0.0, 0.0]))
        self.o_hub2 = mbs.AddObject(ObjectRigidBody2D(
            nodeNumber=self.n_hub2, mass=0.0, inertia=p["J_h"][1],
            visualization=VObjectRigidBody2D(show=False)))
        m_hub2 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.o_hub2, localPosition=[0, 0, 0]))
        m_hub2_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.o_hub2, localPosition=[0, 0, 0]))
        m_tip1_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.link1.elements[-1],
                                                      localPosition=self.link1.tip_local))
        m_tip1 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.link1.elements[-1],
                                               localPosition=self.link1.tip_local))
        mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[m_tip1_pos, m_hub2_pos],
                                            visualization=VObjectJointRevolute2D(show=False)))
        clamp(m_hub2, self.link2, "root")

        if lock_joints:
            # Hubs clamped (for the frequency check only): theta1 and theta2 held.
            mbs.AddObject(ObjectJointGeneric(markerNumbers=[mbs.AddMarker(MarkerBodyRigid(
                bodyNumber=ground, localPosition=[0, 0, 0])), m_hub1],
                constrainedAxes=[0, 0, 0, 0, 0, 1], visualization=VObjectJointGeneric(show=False)))
            mbs.AddObject(ObjectJointGeneric(markerNumbers=[m_tip1, m_hub2],
                constrainedAxes=[0, 0, 0, 0, 0, 1], visualization=VObjectJointGeneric(show=False)))

        # Payload at link 2's tip.
        if p["J_p"] > 0.0:
            n_pay = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[l1 + l2, 0.0, 0.0]))
            o_pay = mbs.AddObject(ObjectRigidBody2D(nodeNumber=n_pay, mass=p["M_p"], inertia=p["J_p"],
                                                    visualization=VObjectRigidBody2D(show=False)))
            m_pay = mbs.AddMarker(MarkerBodyRigid(bodyNumber=o_pay, localPosition=[0, 0, 0]))
            clamp(m_pay, self.link2, "tip")
        elif p["M_p"] > 0.0:
            mbs.AddObject(ObjectMassPoint2D(nodeNumber=self.link2.tip_node, mass=p["M_p"],
                                            visualization=VObjectMassPoint2D(show=False)))

        # Torques: tau1 on hub 1 (reaction on the ground, not modelled); tau2 on hub 2 and -tau2
        # on link 1's tip. Joint torque = gear ratio * motor torque.
        self.l_tau1 = mbs.AddLoad(LoadTorqueVector(markerNumber=m_hub1, loadVector=[0, 0, 0]))
        self.l_tau2 = mbs.AddLoad(LoadTorqueVector(markerNumber=m_hub2, loadVector=[0, 0, 0]))
        self.l_tau2r = mbs.AddLoad(LoadTorqueVector(markerNumber=m_tip1, loadVector=[0, 0, 0]))

        mbs.Assemble()
        self.n_coordinates = len(mbs.systemData.GetODE2Coordinates())

    def set_torque(self, tau):
        g1, g2 = self.p["gear"]
        mbs = self.mbs
        mbs.SetLoadParameter(self.l_tau1, "loadVector", [0.0, 0.0, g1 * tau[0]])
        mbs.SetLoadParameter(self.l_tau2, "loadVector", [0.0, 0.0, g2 * tau[1]])
        mbs.SetLoadParameter(self.l_tau2r, "loadVector", [0.0, 0.0, -g2 * tau[1]])

    def outputs(self, axial_force=False):
        """[theta1, theta2, v1, v2] (and N1, N2) in the current state."""
        mbs = self.mbs
        theta1 = float(mbs.GetNodeOutput(self.n_hub1, OVT.Coordinates)[2])
        phi2 = float(mbs.GetNodeOutput(self.n_hub2, OVT.Coordinates)[2])  # absolute angle of hub 2
        tangent1 = self.link1.tip_tangent_angle(mbs, theta1)
        theta2 = phi2 - tangent1
        p2 = self.link1.tip_position(mbs)
        p3 = self.link2.tip_position(mbs)
        v1 = -math.sin(theta1) * p2[0] + math.cos(theta1) * p2[1]
        d = p3 - np.asarray(mbs.GetNodeOutput(self.n_hub2, OVT.Position))[:2]
        v2 = -math.sin(phi2) * d[0] + math.cos(phi2) * d[1]
        row = [theta1, theta2, v1, v2]
        if axial_force:
            row += [self.link1.axial_force(mbs, -1), self.link2.axial_force(mbs, 0)]
        return row


# ---------------------------------------------------------------------------------------------
# Simulation
# ---------------------------------------------------------------------------------------------


def torque_breaks(profile, duration):
    """Times in (0, duration) where the torque profile jumps."""
    if profile["kind"] == "bang_bang":
        w = profile["width"]
        return [b for b in (w, 2.0 * w) if 0.0 < b < duration]
    return []


def simulate(arm, profile, duration, step, sample=1e-3, rho_inf=0.9, axial_force=False,
             newton_tol=None, index2=False):
    """Generalized-alpha integration from rest; returns (rows, wall seconds).

    The run is split at the torque's jumps. Each piece has a constant torque and starts
    with accelerations computed anew from the state and that torque, so a jump is applied
    exactly at its time; a single run through the jump would blend the two torques over the
    step after it, an O(h) impulse error.
    """
    mbs = arm.mbs
    ratio = sample / step
    every = int(round(ratio))
    if every < 1 or abs(ratio - every) > 1e-9:
        raise ValueError("the sample interval must be a whole multiple of the step")
    n_total = int(round(duration / step))
    if abs(n_total * step - duration) > 1e-9 * duration:
        raise ValueError("the duration must be a whole multiple of the step")
    edges = [0.0] + torque_breaks(profile, duration) + [duration]
    k_edges = [int(round(e / step)) for e in edges]
    for e, k in zip(edges, k_edges):
        if abs(k * step - e) > 1e-9 * max(1.0, e):
            raise ValueError(f"the torque jump at {e} s must fall on a step boundary")

    rows = [[0.0] + arm.outputs(axial_force)]
    state = {"k": 0}

    def post_step(mbs_, t):
        # Called after every completed step (and once for each piece's initial state).
        k = int(round(t / step))
        if k > state["k"]:
            state["k"] = k
            if k % every == 0:
                rows.append([k * step] + arm.outputs(axial_force))
        return True

    mbs.SetPostStepUserFunction(post_step)

    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.adaptiveStep = False
    ti.verboseMode = VERBOSE
    ti.generalizedAlpha.spectralRadius = rho_inf
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.generalizedAlpha.useIndex2Constraints = index2
    # Converged when the residual (N, N m) is below newton_tol (default 1e-12 EA, the level
    # that round-off in the axial forces allows) or 1e-8 of the initial one; with the iteration
    # matrix M/(beta h^2) + K this is far below a meaningful change of state.
    if newton_tol is None:
        newton_tol = 1e-12 * arm.ea
    ti.newton.relativeTolerance = 1e-8
    ti.newton.absoluteTolerance = newton_tol
    ti.newton.useModifiedNewton = False
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.solution.file.write = False
    s.solution.file.writeInitialValues = False
    s.solution.sensors.writePeriod = 1e9

    wall = 0.0
    for piece, (k0, k1) in enumerate(zip(k_edges[:-1], k_edges[1:])):
        if piece > 0:
            current = mbs.systemData.GetSystemState(configuration=exu.ConfigurationType.Current)
            mbs.systemData.SetSystemState(current, configuration=exu.ConfigurationType.Initial)
        arm.set_torque(torque_at(profile, 0.5 * (k0 + k1) * step))
        ti.startTime = k0 * step
        ti.endTime = k1 * step
        ti.numberOfSteps = k1 - k0
        t0 = time.perf_counter()
        ok = mbs.SolveDynamic(s, solverType=exu.DynamicSolverType.GeneralizedAlpha,
                              showHints=SHOW_HINTS)
        wall += time.perf_counter() - t0
        if not ok:
            raise RuntimeError("Exudyn's solver did not converge")
        if state["k"] != k1:
            raise RuntimeError(f"expected to reach step {k1}, the solver reached {state['k']}")
    return rows, wall


def write_csv(path, rows, header_lines, columns):
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as f:
        for line in header_lines:
            f.write("# " + line + "\n")
        f.write(",".join(columns) + "\n")
        for r in rows:
            f.write(",".join(f"{x:.10g}" for x in r) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--payload", type=float, default=None, help="payload mass M_p, kg (default: the spec's)")
    ap.add_argument("--payload-inertia", type=float, default=None, help="payload inertia J_p, kg m^2 (default: the spec's)")
    ap.add_argument("--duration", type=float, default=5.0, help="s (default 5)")
    ap.add_argument("--elements", type=int, default=16, help="elements per link (default 16)")
    ap.add_argument("--step", type=float, default=6.25e-5, help="time step, s (default 6.25e-5)")
    ap.add_argument("--beta", type=float, default=1e-4, help="Kelvin-Voigt bending damping time, s (default 1e-4)")
    ap.add_argument("--ea", type=float, default=1e7, help="axial stiffness EA, N (default 1e7)")
    ap.add_argument("--ei-scale", type=float, default=1.0, help="multiply both links' EI (rigid-limit checks)")
    ap.add_argument("--rho-inf", type=float, default=0.9, help="generalized-alpha spectral radius (default 0.9)")
    ap.add_argument("--sample", type=float, default=1e-3, help="output interval, s (default 1e-3)")
    ap.add_argument("--spec", default=str(DEFAULT_SPEC), help="model_spec spec TOML (default specs/paper.toml)")
    ap.add_argument("--experiment", default=str(DEFAULT_EXPERIMENT),
                    help="experiment TOML whose [torque] is applied (default paper_payload_sweep.toml)")
    ap.add_argument("--axial-force", action="store_true", help="add columns N1, N2")
    ap.add_argument("--output", "-o", required=True, help="CSV path")
    args = ap.parse_args(argv)

    p = load_parameters(args.spec, args.payload, args.payload_inertia, args.ei_scale)
    profile = load_torque(args.experiment)
    arm = Arm(p, args.elements, args.beta, args.ea)
    rows, wall = simulate(arm, profile, args.duration, args.step, args.sample,
                          args.rho_inf, args.axial_force)

    columns = ["t", "theta1", "theta2", "v1", "v2"] + (["N1", "N2"] if args.axial_force else [])
    meta = {
        "exudyn": exu.__version__,
        "element": "ObjectANCFCable2D",
        "elements_per_link": args.elements,
        "step_s": args.step,
        "integrator": f"generalized-alpha, spectral radius {args.rho_inf}",
        "beta_s": args.beta,
        "EA_N": args.ea,
        "payload_kg": p["M_p"],
        "payload_inertia_kgm2": p["J_p"],
        "torque": profile,
        "coordinates": arm.n_coordinates,
        "command": "python validate/reference/fe_reference.py " + " ".join(
            a if a != args.output else str(pathlib.Path(args.output)) for a in (argv if argv is not None else sys.argv[1:])),
    }
    write_csv(args.output, rows, [json.dumps(meta)], columns)
    print(f"{args.output}: {len(rows)} samples, {arm.n_coordinates} coordinates, {wall:.1f} s wall",
          file=sys.stderr)


if __name__ == "__main__":
    main()
