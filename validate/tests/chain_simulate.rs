//! Runs of chains of one, three and four links on the numeric reference model, against what
//! holds exactly in the continuous equations: the base angular momentum `∂T/∂θ̇1` grows by the
//! first motor's angular impulse alone (the frames turn with `θ1`, so `∂T/∂θ1 = 0`, and `K`,
//! `D` do not act on `θ1`), and without damping or torque the energy `T + U` is conserved.
//! RK4 keeps either only to its truncation error, so each check runs at two steps and asks
//! that the departure fall as `h⁴` (16× for a halved step; at least 12×) down to round-off.

mod common;
use common::four_links;
use model_spec::{DampingSpec, ModalModel, Spec, Torque};
use validate::model::Dynamics;
use validate::simulate::{simulate, Outputs, SimulationOptions};

const ONE_LINK: &str = include_str!("../../model_spec/specs/one_link.toml");
const THREE_LINKS: &str = include_str!("../../model_spec/specs/three_links.toml");

/// Whether the departures `coarse` at a step `h` and `fine` at `h / 2` fall as RK4's `h⁴`
/// (by at least 12×, of the 16× of `h⁴`), or `fine` is at round-off, `floor`.
fn falls_as_h4(coarse: f64, fine: f64, floor: f64) -> bool {
    fine <= floor || fine * 12.0 <= coarse
}

/// The chains of the checks, each with a bang-bang torque of one amplitude per motor.
fn chains() -> Vec<(Spec, Vec<f64>)> {
    vec![
        (Spec::from_toml_str(ONE_LINK).expect("one link"), vec![0.2]),
        (
            Spec::from_toml_str(THREE_LINKS).expect("three links"),
            vec![0.2, -0.1, 0.05],
        ),
        (
            four_links([1.5, 1.0, 1.0, 1.0]),
            vec![0.3, 0.1, -0.05, 0.02],
        ),
    ]
}

#[test]
fn the_base_angular_momentum_grows_by_the_first_motors_angular_impulse() {
    let width = 0.1;
    for (spec, amplitude) in chains() {
        let links = spec.links.len();
        let gear = spec.hub.gear_ratio[0];
        let tau1 = amplitude[0];
        let torque = Torque::BangBang { amplitude, width };
        let model = ModalModel::new(&spec).expect("modal model");
        let departure = |step: f64| {
            validate::with_numeric_chain!(&model, DOF, LINKS, |arm| {
                let options = SimulationOptions::new(step, 0.3);
                let run = simulate(&arm, &torque, [0.0; DOF], [0.0; DOF], &options).expect("run");
                let mut worst: f64 = 0.0;
                for (k, (q, qd)) in run.q.iter().zip(&run.qd).enumerate() {
                    let mass = arm.dynamics.mass_matrix(q);
                    let momentum: f64 = (0..DOF).map(|j| mass[0][j] * qd[j]).sum();
                    // The held torque's impulse up to t_k: +τ1 until `width`, −τ1 until twice it.
                    let t = k as f64 * step;
                    let impulse = tau1 * (t.min(width) - (t - width).clamp(0.0, width));
                    worst = worst.max((momentum - gear * impulse).abs());
                }
                worst
            })
            .expect("a listed chain")
        };
        let (coarse, fine) = (departure(1e-3), departure(5e-4));
        let scale = gear * tau1.abs() * width;
        assert!(
            falls_as_h4(coarse, fine, 1e-12 * scale),
            "{links} links: |p_θ1 − G_1 ∫τ_1| reaches {coarse:e} at 1 ms, {fine:e} at 0.5 ms \
             (impulse {scale})"
        );
        assert!(
            fine < 1e-4 * scale,
            "{links} links: {fine:e} at 0.5 ms (impulse {scale})"
        );
    }
}

#[test]
fn energy_is_conserved_without_damping_and_torque() {
    for (mut spec, _) in chains() {
        spec.damping = DampingSpec::SqrtStiffnessFactor(0.0);
        let links = spec.links.len();
        let model = ModalModel::new(&spec).expect("modal model");
        let drift = |step: f64| {
            validate::with_numeric_chain!(&model, DOF, LINKS, |arm| {
                // A bent, deflected, spinning chain released with no torque.
                let mut q0 = [0.0; DOF];
                let mut qd0 = [0.0; DOF];
                for joint in 0..LINKS {
                    q0[joint] = 0.3 * joint as f64;
                    qd0[joint] = 0.5 - 0.2 * joint as f64;
                }
                for (mode, q) in q0[LINKS..].iter_mut().enumerate() {
                    *q = 2e-3 / (mode + 1) as f64;
                }
                let options = SimulationOptions::new(step, 0.2).with_outputs(Outputs::Full);
                let run = simulate(&arm, &Torque::Zero, q0, qd0, &options).expect("run");
                let first = run.energy[0];
                let drift = run
                    .energy
                    .iter()
                    .map(|e| (e - first).abs())
                    .fold(0.0, f64::max);
                (drift, first)
            })
            .expect("a listed chain")
        };
        let ((coarse, energy), (fine, _)) = (drift(4e-4), drift(2e-4));
        assert!(energy > 0.0, "{links} links: energy {energy}");
        assert!(
            falls_as_h4(coarse, fine, 1e-12 * energy),
            "{links} links: T + U drifts by {coarse:e} J at 0.4 ms, {fine:e} J at 0.2 ms, of \
             {energy} J"
        );
        assert!(
            fine < 1e-6 * energy,
            "{links} links: {fine:e} J of {energy} J"
        );
    }
}
