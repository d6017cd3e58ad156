//! How the simulation reads its torque input: sampled at the start of each integration step
//! and held over the step (a zero-order hold; MODEL.md, "The paper's experiment"). The
//! inputs themselves, `τ(t)` exactly as defined, are [`model_spec::Torque`].

use model_spec::MotorTorque;

/// Fraction of a step by which [`held_over_step`] looks past the step start.
///
/// Why: step start times are computed as `k · h` in floating point, and `k · h` can land one
/// ulp below a switching instant that it equals in exact arithmetic (e.g. a bang-bang edge at
/// `w = k h`). Without this offset the old value would be held for a whole extra step. The
/// offset is far below any step and any sensible switching time resolution, so it moves no
/// edge that is really inside a step.
pub const SWITCH_TOLERANCE: f64 = 1e-9;

/// The torque `[τ_1, …, τ_n]` (N m) held over the integration step `[t_start, t_start + step)`:
/// the value at the step start, where a switching instant within
/// [`SWITCH_TOLERANCE`]` · step` after the start counts as at the start (see there for why).
pub fn held_over_step<const MOTORS: usize>(
    torque: &MotorTorque<'_, MOTORS>,
    t_start: f64,
    step: f64,
) -> [f64; MOTORS] {
    torque.at(t_start + SWITCH_TOLERANCE * step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_spec::Torque;

    #[test]
    fn held_torque_is_not_shifted_by_round_off_in_step_start_times() {
        // h = 0.3 is stored slightly below 3/10, so the step start k·h can round to one ulp
        // below the correctly rounded edge time 3k/10. For those k the held value must be
        // the one after the edge, although `at(k·h)` (exact semantics) still gives the one
        // before it.
        let step = 0.3;
        let mut checked = 0;
        for k in 1..200_u32 {
            let start = f64::from(k) * step;
            let edge = f64::from(3 * k) / 10.0;
            if start < edge {
                let torque = Torque::BangBang {
                    amplitude: vec![1.0, -1.0],
                    width: edge,
                };
                let torque = torque.for_motors::<2>().expect("two motors");
                assert_eq!(torque.at(start), [1.0, -1.0], "k = {k}: at() is exact");
                assert_eq!(
                    held_over_step(&torque, start, step),
                    [-1.0, 1.0],
                    "k = {k}: the edge at k·h holds over the step starting there"
                );
                checked += 1;
            }
        }
        assert!(checked > 0, "no round-off case found to exercise");
    }
}
