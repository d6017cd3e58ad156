//! End to end on a system with a known resonance: simulate a free hub carrying one damped
//! spring-mass mode under the paper's bang-bang torque, take Table III's free-decay spectrum
//! of the mode's acceleration (the record after the input ends), and find the resonance at
//! the linearised damped frequency, to within half a frequency bin of the paper's 5 s
//! record (MODEL.md, Table III).

use model_spec::Torque;
use validate::analysis::peaks::{find_peaks, PeakOptions};
use validate::linear::modal::{HubCondition, ModalSystem};
use validate::model::linear_system::LinearSystem;
use validate::model::{Arm, ModelMatrices};
use validate::paper::spectra::{padded_length, record_psd};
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

#[test]
fn free_decay_spectrum_peaks_at_the_linearised_damped_frequency() {
    let omega = std::f64::consts::TAU * NATURAL_FREQUENCY_HZ;
    let stiffness = omega * omega * REDUCED_MASS;
    let damping = 2.0 * DAMPING_RATIO * (stiffness * REDUCED_MASS).sqrt();
    // `a_2` of the linear system is `Q̈` of its last coordinate, the mode.
    let system = LinearSystem::new(
        [[HUB_INERTIA, COUPLING], [COUPLING, MODAL_MASS]],
        [[0.0, 0.0], [0.0, stiffness]],
    );
    let arm = Arm::new(
        system,
        ModelMatrices::new(system.stiffness, [[0.0, 0.0], [0.0, damping]], [1.0, 1.0]),
    );

    let linearised = ModalSystem {
        rigid_coordinates: 1,
        ..ModalSystem::of_arm(&arm, &[0.0; 2])
    };
    let modes = linearised
        .analyse(HubCondition::Free)
        .expect("modal analysis");
    assert!((modes.natural[0].frequency_hz - NATURAL_FREQUENCY_HZ).abs() < 1e-12);
    assert!((modes.damped[0].damping_ratio - DAMPING_RATIO).abs() < 1e-12);
    let damped_frequency = modes.damped[0].damped_frequency_hz;

    // Only the hub is driven. (With `DOF = 2` the second motor's `G_2 τ_2` acts on the modal
    // coordinate itself, and `[0.2, 0.2]` N m happens to give that coordinate no acceleration
    // at all, `M⁻¹ [τ, τ] = [τ / J, 0]` for `J = c`: the mode would ring only with round-off.)
    let torque = Torque::BangBang {
        amplitude: vec![0.2, 0.0],
        width: 1.0,
    };
    let run = simulate(
        &arm,
        &torque,
        [0.0; 2],
        [0.0; 2],
        &SimulationOptions::paper(),
    )
    .expect("run");
    let acceleration = run.tip_acceleration_of(1).expect("link 2");
    // The torque is zero from t = 2w = 2 s on: the arm vibrates freely there, and the
    // spectrum of that part of the record has no input comb.
    let input_end = run.time.partition_point(|&t| t < 2.0);
    assert!(run.torque[input_end..].iter().all(|tau| *tau == [0.0, 0.0]));
    let free_decay = &acceleration[input_end..];
    let padded = padded_length(free_decay.len(), run.step, 1.0, 3.0).expect("padding");
    let (frequencies, psd) = record_psd(free_decay, run.step, padded).expect("psd");
    // Bin 0 holds the removed mean.
    let peaks = find_peaks(
        &frequencies[1..],
        &psd[1..],
        &PeakOptions {
            max_peaks: Some(1),
            min_frequency: 0.5,
            max_frequency: 100.0,
            ..PeakOptions::default()
        },
    )
    .expect("peaks");
    assert_eq!(peaks.len(), 1);
    // Half a bin of the paper's 5 s record.
    let tolerance = 0.5 / run.time[run.len() - 1];
    assert!(
        (peaks[0].frequency - damped_frequency).abs() < tolerance,
        "resonance found at {} Hz, linearised damped frequency {damped_frequency} Hz \
         (tolerance {tolerance} Hz)",
        peaks[0].frequency,
    );
}
