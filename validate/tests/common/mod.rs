//! Helpers shared by the integration tests of `validate`.

// Each test crate compiles this module on its own and uses a subset of it.
#![allow(dead_code)]

use std::process::{Command, Output};

use serde_json::Value;

/// Runs the `flexarm` binary from the workspace root, so the default spec and experiment
/// paths resolve.
pub fn flexarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("flexarm runs")
}

/// Runs `flexarm`, asserts success and parses its standard output as JSON.
pub fn json(args: &[&str]) -> Value {
    let output = flexarm(args);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("stdout is JSON")
}

/// The keys of a JSON object, sorted.
pub fn sorted_keys(value: &Value) -> Vec<&str> {
    let mut keys: Vec<&str> = value
        .as_object()
        .expect("an object")
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    keys
}

/// A JSON array of numbers.
pub fn numbers(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .expect("an array")
        .iter()
        .map(|v| v.as_f64().expect("a number"))
        .collect()
}

/// splitmix64: a small seeded generator so that every run checks the same states.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[-bound, bound]`.
    pub fn symmetric(&mut self, bound: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        bound * (2.0 * unit - 1.0)
    }

    /// A state with `|θ| ≤ π`, `|q| ≤ 0.05 m`, `|Q̇| ≤ 5` (the cross-check's range).
    pub fn state<const DOF: usize>(&mut self) -> ([f64; DOF], [f64; DOF]) {
        let q = std::array::from_fn(|k| {
            if k < 2 {
                self.symmetric(std::f64::consts::PI)
            } else {
                self.symmetric(0.05)
            }
        });
        let qd = std::array::from_fn(|_| self.symmetric(5.0));
        (q, qd)
    }
}

/// A chain of four links for the chain tests: Table I's links 1 and 2, each twice, hubs and
/// motors of its own, a 50 g payload, one mode per link, the gear ratios `gear_ratio`.
pub fn four_links(gear_ratio: [f64; 4]) -> model_spec::Spec {
    let mut spec = model_spec::Spec::paper()
        .with_payload_mass(0.05)
        .expect("payload")
        .with_modes_per_link(1)
        .expect("one mode");
    spec.links = [0, 1, 0, 1].map(|link| spec.links[link]).to_vec();
    spec.hub.inertia = vec![0.02, 0.003, 0.01, 0.002];
    spec.hub.gear_ratio = gear_ratio.to_vec();
    spec.hub.motor_mass = vec![0.5, 0.4, 0.3];
    spec.validate().expect("four links");
    spec
}
