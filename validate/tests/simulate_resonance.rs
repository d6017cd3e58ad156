//! End to end on a system with a known resonance: simulate a free hub carrying one damped
//! spring-mass mode under the paper's bang-bang torque, take the PSD of the mode's
//! acceleration, divide by the input's spectrum, and find the resonance at the linearised
//! damped frequency, to within half a frequency bin (MODEL.md, Table III).

use validate::analysis::peaks::{find_peaks, PeakOptions};
use validate::analysis::spectrum::{bang_bang_mask, normalise_by_input, periodogram, Window};
use validate::linear::modal::{HubCondition, LinearisedModel};
use validate::model::{Dynamics, ModelMatrices};
use validate::simulate::torque::Torque;
use validate::simulate::{simulate, SimulationOptions};

/// Hub inertia `J`, modal mass `m`, inertial coupling `c`: `M = [[J, c], [c, m]]`.
const HUB_INERTIA: f64 = 0.05;
const MODAL_MASS: f64 = 0.1;
const COUPLING: f64 = 0.05;
/// Free-hub modal mass `m − c²/J`, kg.
const REDUCED_MASS: f64 = MODAL_MASS - COUPLING * COUPLING / HUB_INERTIA;
/// Target free-hub natural frequency, Hz, and damping ratio.
const NATURAL_FREQUENCY_HZ: f64 = 7.3;
const DAMPING_RATIO: f64 = 0.05;

struct HubWithMode {
    stiffness: f64,
}

impl Dynamics<2> for HubWithMode {
    fn mass_matrix(&self, _q: &[f64; 2]) -> [[f64; 2]; 2] {
        [[HUB_INERTIA, COUPLING], [COUPLING, MODAL_MASS]]
    }
    fn velocity_terms(&self, _q: &[f64; 2], _qd: &[f64; 2]) -> ([f64; 2], [f64; 2]) {
        ([0.0; 2], [0.0; 2])
    }
    fn kinetic_energy(&self, _q: &[f64; 2], qd: &[f64; 2]) -> f64 {
        0.5 * (HUB_INERTIA * qd[0] * qd[0]
            + 2.0 * COUPLING * qd[0] * qd[1]
            + MODAL_MASS * qd[1] * qd[1])
    }
    fn potential_energy(&self, q: &[f64; 2]) -> f64 {
        0.5 * self.stiffness * q[1] * q[1]
    }
    fn tip_positions(&self, q: &[f64; 2]) -> [[f64; 2]; 2] {
        [[0.0, q[0]], [0.0, q[1]]]
    }
    fn tip_accelerations(&self, _q: &[f64; 2], _qd: &[f64; 2], qdd: &[f64; 2]) -> [[f64; 2]; 2] {
        [[0.0, qdd[0]], [0.0, qdd[1]]]
    }
    fn link_normals(&self, _q: &[f64; 2]) -> [[f64; 2]; 2] {
        [[0.0, 1.0], [0.0, 1.0]]
    }
}

#[test]
fn normalised_response_peaks_at_the_linearised_damped_frequency() {
    let omega = std::f64::consts::TAU * NATURAL_FREQUENCY_HZ;
    let stiffness = omega * omega * REDUCED_MASS;
    let damping = 2.0 * DAMPING_RATIO * (stiffness * REDUCED_MASS).sqrt();
    let arm = HubWithMode { stiffness };
    let matrices = ModelMatrices {
        stiffness: [[0.0, 0.0], [0.0, stiffness]],
        damping: [[0.0, 0.0], [0.0, damping]],
        gear_ratio: [1.0, 1.0],
    };

    let linearised = LinearisedModel {
        rigid_coordinates: 1,
        ..LinearisedModel::of_backend(&arm, &matrices, &[0.0; 2])
    };
    let modes = linearised
        .analyse(HubCondition::Free)
        .expect("modal analysis");
    assert!((modes.natural[0].frequency_hz - NATURAL_FREQUENCY_HZ).abs() < 1e-12);
    assert!((modes.damped[0].damping_ratio - DAMPING_RATIO).abs() < 1e-12);
    let damped_frequency = modes.damped[0].damped_frequency_hz;

    let torque = Torque::BangBang {
        amplitude: [0.2, 0.2],
        width: 1.0,
    };
    let run = simulate(
        &arm,
        &matrices,
        &torque,
        [0.0; 2],
        [0.0; 2],
        &SimulationOptions::paper(),
    )
    .expect("run");
    let acceleration = run.tip_acceleration_of(1).expect("link 2");
    // Divide by the PSD of the applied torque, estimated the same way (see
    // `normalise_by_input`), except near the input's zeros.
    let applied_torque: Vec<f64> = run.torque.iter().map(|tau| tau[0]).collect();
    let psd = periodogram(&acceleration, run.step, Window::Hann).expect("psd");
    let input_psd = periodogram(&applied_torque, run.step, Window::Hann).expect("psd");
    let keep = bang_bang_mask(&psd.frequency, 1.0, 0.1).expect("mask");
    let normalised = normalise_by_input(&psd, &input_psd.density, &keep).expect("normalised");
    let (frequencies, gains) = normalised.valid_bins();
    let peaks = find_peaks(
        &frequencies,
        &gains,
        &PeakOptions {
            max_peaks: Some(1),
            min_frequency: 0.5,
            max_frequency: 100.0,
            ..PeakOptions::default()
        },
    )
    .expect("peaks");
    assert_eq!(peaks.len(), 1);
    assert!(
        (peaks[0].frequency - damped_frequency).abs() < 0.5 * psd.resolution,
        "resonance found at {} Hz, linearised damped frequency {damped_frequency} Hz (Δf = {} Hz)",
        peaks[0].frequency,
        psd.resolution
    );
}
