//! Input shapers and joint controllers against independent routes: the shapers' impulses
//! against their closed forms, a linear mode driven by a shaped step against its exact
//! solution, the shaped command's total impulse, and the LQR closed loop simulated on the
//! nonlinear arm against the eigenvalues of `A_d − B_d K` from `linearise`.

use model_spec::{ModalModel, ShaperKind, Spec, Torque};
use validate::control::controller::{design_lqr, eigenvalues, JointController};
use validate::control::robustness::LQR_WEIGHTS;
use validate::control::shaper::{ShapedMode, Shaper};
use validate::model::generated::GeneratedModes1;
use validate::simulate::{simulate_with_feedback, SimulationOptions};

const PI: f64 = std::f64::consts::PI;

fn mode(frequency_hz: f64, damping_ratio: f64) -> ShapedMode {
    ShapedMode {
        frequency_hz,
        damping_ratio,
    }
}

fn times_and_amplitudes(shaper: &Shaper) -> (Vec<f64>, Vec<f64>) {
    shaper
        .impulses
        .iter()
        .map(|impulse| (impulse.time_s, impulse.amplitude))
        .unzip()
}

fn assert_close(found: &[f64], expected: &[f64], tolerance: f64) {
    assert_eq!(
        found.len(),
        expected.len(),
        "{found:?} against {expected:?}"
    );
    for (f, e) in found.iter().zip(expected) {
        assert!((f - e).abs() <= tolerance, "{found:?} against {expected:?}");
    }
}

#[test]
fn zv_zvd_and_ei_impulses_are_their_closed_forms() {
    // Undamped, 2 Hz (T = 0.5 s): ZV [½, ½] at [0, T/2]; ZVD [¼, ½, ¼] at [0, T/2, T];
    // Singer & Seering's EI [(1 + V)/4, (1 − V)/2, (1 + V)/4] at [0, T/2, T].
    let undamped = mode(2.0, 0.0);
    let zv = Shaper::for_mode(ShaperKind::Zv, undamped, 0.05).unwrap();
    let (t, a) = times_and_amplitudes(&zv);
    assert_close(&t, &[0.0, 0.25], 1e-15);
    assert_close(&a, &[0.5, 0.5], 1e-15);
    let zvd = Shaper::for_mode(ShaperKind::Zvd, undamped, 0.05).unwrap();
    let (t, a) = times_and_amplitudes(&zvd);
    assert_close(&t, &[0.0, 0.25, 0.5], 1e-15);
    assert_close(&a, &[0.25, 0.5, 0.25], 1e-15);
    let v = 0.05;
    let ei = Shaper::for_mode(ShaperKind::Ei, undamped, v).unwrap();
    let (t, a) = times_and_amplitudes(&ei);
    assert_close(&t, &[0.0, 0.25, 0.5], 1e-15);
    assert_close(
        &a,
        &[(1.0 + v) / 4.0, (1.0 - v) / 2.0, (1.0 + v) / 4.0],
        1e-15,
    );

    // Damped, ζ = 0.1 at a damped frequency of 3 Hz: K = exp(−ζπ/√(1 − ζ²)), T_d = 1/3 s.
    let zeta: f64 = 0.1;
    let k = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
    let damped = mode(3.0, zeta);
    let zv = Shaper::for_mode(ShaperKind::Zv, damped, 0.05).unwrap();
    let (t, a) = times_and_amplitudes(&zv);
    assert_close(&t, &[0.0, 1.0 / 6.0], 1e-15);
    assert_close(&a, &[1.0 / (1.0 + k), k / (1.0 + k)], 1e-15);
    let zvd = Shaper::for_mode(ShaperKind::Zvd, damped, 0.05).unwrap();
    let (t, a) = times_and_amplitudes(&zvd);
    let s = (1.0 + k) * (1.0 + k);
    assert_close(&t, &[0.0, 1.0 / 6.0, 1.0 / 3.0], 1e-15);
    assert_close(&a, &[1.0 / s, 2.0 * k / s, k * k / s], 1e-15);
}

#[test]
fn ei_leaves_its_tolerance_at_the_design_mode_and_nothing_at_two_frequencies_either_side() {
    let v = 0.05;
    for zeta in [0.0, 0.02, 0.1] {
        let design = mode(5.0, zeta);
        let ei = Shaper::for_mode(ShaperKind::Ei, design, v).unwrap();
        let omega = design.natural_angular_frequency();
        let at_design = ei.residual_vibration(omega, zeta);
        assert!((at_design - v).abs() < 1e-12, "ζ = {zeta}: V = {at_design}");
        if zeta == 0.0 {
            // V(ω) = |A1 + A2 e^{iπr} + A3 e^{2iπr}| = |A2 + 2 A1 cos(πr)|, r = ω/ω_m:
            // zero where cos(πr) = −(1 − V)/(1 + V), at two r either side of 1.
            let c: f64 = -(1.0 - v) / (1.0 + v);
            let r_low = c.acos() / PI;
            let r_high = 2.0 - r_low;
            for r in [r_low, r_high] {
                assert!(ei.residual_vibration(r * omega, 0.0) < 1e-14, "r = {r}");
            }
            assert!(r_low < 1.0 && r_high > 1.0);
        }
    }
}

/// The exact response of `x'' + 2ζω x' + ω² x = ω² u(t)` from rest to a unit step at `t0`
/// (steady value 1), at `t`.
fn step_response(omega: f64, zeta: f64, t0: f64, t: f64) -> f64 {
    if t < t0 {
        return 0.0;
    }
    let s = t - t0;
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    1.0 - (-zeta * omega * s).exp()
        * ((omega_d * s).cos() + zeta * omega / omega_d * (omega_d * s).sin())
}

#[test]
fn a_linear_mode_driven_by_a_shaped_step_is_still_after_the_shaper() {
    // Each shaper on one mode and ZVD on two modes: the shaped step is Σ A_i H(t − t_i), so
    // the exact response is Σ A_i s(t − t_i); after the last impulse it equals 1 to round-off
    // (zero residual vibration). EI leaves its tolerance V of the unshaped oscillation.
    let cases = [(0.0, 4.0), (0.05, 4.0), (0.2, 1.5)];
    for (zeta, frequency_hz) in cases {
        let design = mode(frequency_hz, zeta);
        let omega = design.natural_angular_frequency();
        for kind in [ShaperKind::Zv, ShaperKind::Zvd] {
            let shaper = Shaper::for_mode(kind, design, 0.05).unwrap();
            let mut worst: f64 = 0.0;
            for k in 0..400 {
                let t = shaper.duration_s + 0.01 * k as f64;
                let x: f64 = shaper
                    .impulses
                    .iter()
                    .map(|i| i.amplitude * step_response(omega, zeta, i.time_s, t))
                    .sum();
                worst = worst.max((x - 1.0).abs());
            }
            assert!(worst < 1e-14, "{kind} at ζ = {zeta}: residual {worst}");
        }
    }
    let modes = [mode(2.0, 0.01), mode(7.3, 0.03)];
    let shaper = Shaper::for_modes(ShaperKind::Zvd, &modes, 0.05).unwrap();
    assert_eq!(shaper.impulses.len(), 9);
    for design in modes {
        let omega = design.natural_angular_frequency();
        let zeta = design.damping_ratio;
        for k in 0..200 {
            let t = shaper.duration_s + 0.013 * k as f64;
            let x: f64 = shaper
                .impulses
                .iter()
                .map(|i| i.amplitude * step_response(omega, zeta, i.time_s, t))
                .sum();
            assert!((x - 1.0).abs() < 1e-14, "mode {design:?} at t = {t}: {x}");
        }
    }
}

#[test]
fn shaper_impulses_sum_to_one_in_ascending_time_from_zero() {
    let modes = [mode(3.1, 0.02), mode(11.0, 0.05), mode(23.0, 0.01)];
    for kind in ShaperKind::ALL {
        let shaper = Shaper::for_modes(kind, &modes, 0.05).unwrap();
        let total: f64 = shaper.impulses.iter().map(|i| i.amplitude).sum();
        assert!((total - 1.0).abs() < 1e-15, "{kind}: {total}");
        assert_eq!(shaper.impulses[0].time_s, 0.0);
        assert!(shaper
            .impulses
            .windows(2)
            .all(|w| w[0].time_s < w[1].time_s));
        assert!(shaper.impulses.iter().all(|i| i.amplitude > 0.0));
        assert_eq!(shaper.duration_s, shaper.impulses.last().unwrap().time_s);
    }
}

#[test]
fn a_shaped_command_keeps_its_total_impulse() {
    // A pulse of (1, −2) N m for 0.4 s at h = 1 ms, shaped by a ZVD on two modes whose
    // impulses fall between steps: Σ s_k h = Σ τ_k h once the shaped command has ended.
    let h = 1e-3;
    let command =
        Torque::from_samples(vec![0.0, 0.4], vec![vec![1.0, -2.0], vec![0.0, 0.0]]).unwrap();
    let command = command.for_motors::<2>().unwrap();
    let shaper =
        Shaper::for_modes(ShaperKind::Zvd, &[mode(2.37, 0.03), mode(9.1, 0.01)], 0.05).unwrap();
    let samples = 2000;
    let held: Vec<[f64; 2]> = (0..samples).map(|k| command.at(k as f64 * h)).collect();
    let shaped = shaper.shape_samples(&held, h).unwrap();
    for motor in 0..2 {
        let before: f64 = held.iter().map(|tau| tau[motor] * h).sum();
        let after: f64 = shaped.iter().map(|tau| tau[motor] * h).sum();
        assert!(
            (after - before).abs() < 1e-13,
            "motor {}: {after} against {before}",
            motor + 1
        );
    }
    // The shaped command ends one step after the command and the shaper: 0.4 s + duration.
    let last = shaped.iter().rposition(|tau| tau != &[0.0, 0.0]).unwrap();
    assert_eq!(last, ((0.4 + shaper.duration_s) / h).floor() as usize);
}

#[test]
fn the_lqr_closed_loop_on_the_arm_has_the_eigenvalues_of_a_minus_b_k() {
    // One mode per link, 40 g payload, regulated about θ* = (0.3, −0.2) at a 2 ms period.
    // Route 1: eigenvalues of A_d − B_d K (linearise, zero-order hold, Riccati).
    // Route 2: the closed loop simulated on the nonlinear arm (RK4 at 0.1 ms) over one
    // period from θ* ± ε e_j gives the columns of its one-period map by central differences.
    let model = ModalModel::new(
        &Spec::paper()
            .with_modes_per_link(1)
            .unwrap()
            .with_payload_mass(0.04)
            .unwrap(),
    )
    .unwrap();
    let arm = GeneratedModes1::arm(&model).unwrap();
    let setpoint = [0.3, -0.2];
    let period = 2e-3;
    let design = design_lqr(&arm, &model, setpoint, &LQR_WEIGHTS, period).unwrap();
    assert!(design.spectral_radius < 1.0, "{}", design.spectral_radius);
    let reference = model_spec::Reference::Setpoint { theta: setpoint };
    let controller = JointController::lqr(design.clone(), &reference, 20);
    const DOF: usize = 4;
    let h = period / 20.0;
    let mut options = SimulationOptions::new(h, period);
    options.check_stability = false;
    let epsilon = 1e-6;
    let one_period = |x0: [f64; 2 * DOF]| -> [f64; 2 * DOF] {
        let mut q0 = [0.0; DOF];
        let mut qd0 = [0.0; DOF];
        q0.copy_from_slice(&x0[..DOF]);
        qd0.copy_from_slice(&x0[DOF..]);
        q0[0] += setpoint[0];
        q0[1] += setpoint[1];
        let mut held = [0.0; 2];
        let law = |t: f64, q: &[f64; DOF], qd: &[f64; DOF]| {
            if t == 0.0 {
                held = controller.torque(t, q, qd);
            }
            Ok(held)
        };
        let run = simulate_with_feedback(&arm, law, q0, qd0, &options).unwrap();
        let (q, qd) = (run.q[run.len() - 1], run.qd[run.len() - 1]);
        let mut x = [0.0; 2 * DOF];
        x[..DOF].copy_from_slice(&q);
        x[DOF..].copy_from_slice(&qd);
        x[0] -= setpoint[0];
        x[1] -= setpoint[1];
        x
    };
    let mut map = nalgebra::DMatrix::zeros(2 * DOF, 2 * DOF);
    for j in 0..2 * DOF {
        let mut plus = [0.0; 2 * DOF];
        plus[j] = epsilon;
        let mut minus = [0.0; 2 * DOF];
        minus[j] = -epsilon;
        let (xp, xm) = (one_period(plus), one_period(minus));
        for i in 0..2 * DOF {
            map[(i, j)] = (xp[i] - xm[i]) / (2.0 * epsilon);
        }
    }
    let simulated = eigenvalues(&map).unwrap();
    assert_eq!(simulated.len(), design.closed_loop.len());
    // Each eigenvalue of A_d − B_d K has a simulated one within the error of RK4 over the
    // period (20 steps of local error ~(λh)⁵/120 at the fastest |λ| ≈ 600 /s, h = 0.1 ms).
    let mut unmatched = simulated.clone();
    for expected in &design.closed_loop {
        let (nearest, distance) = unmatched
            .iter()
            .enumerate()
            .map(|(i, z)| (i, (z.re - expected.re).hypot(z.im - expected.im)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            distance < 1e-7,
            "A_d − B_d K's {expected:?}: nearest simulated {:?} at {distance:e}",
            unmatched[nearest]
        );
        unmatched.remove(nearest);
    }
    assert!(simulated.iter().all(|z| z.modulus() < 1.0));
}
