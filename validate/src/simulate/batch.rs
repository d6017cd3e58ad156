//! Many independent runs at once: [`simulate_batch`] runs each [`BatchRun`] through
//! [`simulate`] on rayon's threads and returns the results in the order of the input.
//! Each run is computed alone, on one thread, by the same code as a lone call of
//! [`simulate`], so a batch gives the bits of the sequential runs whatever the thread count
//! or the scheduling. [`simulate_batch_with`] reduces each result on the thread that ran it
//! (to the few numbers a sweep keeps, say), so that a batch never holds more than one
//! trajectory per thread.

use rayon::prelude::*;

use super::{simulate, SimulationError, SimulationOptions, Trajectory};
use crate::model::{Arm, Dynamics};
use model_spec::Torque;

/// One run of a batch: the arguments of [`simulate`].
#[derive(Debug)]
pub struct BatchRun<'a, const DOF: usize, B, const LINKS: usize = 2> {
    /// The arm: its backend and constant matrices.
    pub arm: &'a Arm<B, DOF, LINKS>,
    /// The torque input.
    pub torque: &'a Torque,
    /// `Q(0)`.
    pub q0: [f64; DOF],
    /// `Q̇(0)`.
    pub qd0: [f64; DOF],
    /// Step, duration, checks and outputs.
    pub options: SimulationOptions,
}

impl<const DOF: usize, B, const LINKS: usize> Clone for BatchRun<'_, DOF, B, LINKS> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<const DOF: usize, B, const LINKS: usize> Copy for BatchRun<'_, DOF, B, LINKS> {}

impl<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>> BatchRun<'_, DOF, B, LINKS> {
    /// This run alone: [`simulate`] with its arguments.
    ///
    /// # Errors
    /// Those of [`simulate`].
    pub fn run(&self) -> Result<Trajectory<DOF, LINKS>, SimulationError> {
        simulate(self.arm, self.torque, self.q0, self.qd0, &self.options)
    }
}

/// Every run of `runs` on rayon's threads (the global pool, or the pool the caller
/// `install`s), each result at the index of its run. A failing run does not stop the
/// others: its entry is its [`SimulationError`].
pub fn simulate_batch<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
    runs: &[BatchRun<'_, DOF, B, LINKS>],
) -> Vec<Result<Trajectory<DOF, LINKS>, SimulationError>> {
    simulate_batch_with(runs, |result| result)
}

/// [`simulate_batch`] with each result passed through `reduce` on the thread that ran it, as
/// soon as its run ends: the entries are `reduce` of the lone runs, in the order of `runs`.
pub fn simulate_batch_with<
    const DOF: usize,
    const LINKS: usize,
    B: Dynamics<DOF, LINKS>,
    T: Send,
>(
    runs: &[BatchRun<'_, DOF, B, LINKS>],
    reduce: impl Fn(Result<Trajectory<DOF, LINKS>, SimulationError>) -> T + Sync + Send,
) -> Vec<T> {
    runs.par_iter().map(|run| reduce(run.run())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::generated::GeneratedModes1;
    use crate::simulate::Outputs;
    use model_spec::{ModalModel, Spec};

    #[test]
    fn a_batch_gives_the_sequential_runs_bit_for_bit_in_input_order() {
        let models: Vec<ModalModel> = [0.0, 0.05, 0.1]
            .iter()
            .map(|&payload| {
                let spec = Spec::paper()
                    .with_modes_per_link(1)
                    .and_then(|spec| spec.with_payload_mass(payload))
                    .expect("a valid payload");
                ModalModel::new(&spec).expect("mode shapes")
            })
            .collect();
        let arms: Vec<Arm<GeneratedModes1, 4>> = models
            .iter()
            .map(|model| GeneratedModes1::arm(model).expect("1 mode per link"))
            .collect();
        let torques: Vec<Torque> = [0.1, 0.2, -0.3]
            .iter()
            .map(|&amplitude| Torque::BangBang {
                amplitude: vec![amplitude, -amplitude],
                width: 0.25,
            })
            .collect();
        let mut runs = Vec::new();
        for arm in &arms {
            for (k, torque) in torques.iter().enumerate() {
                runs.push(BatchRun {
                    arm,
                    torque,
                    q0: [0.0, 0.1 * k as f64, 0.0, 0.0],
                    qd0: [0.0; 4],
                    options: SimulationOptions::new(1e-3, 1.0).with_outputs(if k == 1 {
                        Outputs::State
                    } else {
                        Outputs::Full
                    }),
                });
            }
        }
        // One run that fails (a step outside RK4's region) keeps its place.
        runs.insert(
            4,
            BatchRun {
                options: SimulationOptions::new(0.1, 1.0),
                ..runs[0]
            },
        );
        let sequential: Vec<_> = runs.iter().map(BatchRun::run).collect();
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool");
            let batch = pool.install(|| simulate_batch(&runs));
            assert_eq!(batch.len(), runs.len());
            for (index, (parallel, alone)) in batch.iter().zip(&sequential).enumerate() {
                match (parallel, alone) {
                    // `Trajectory`'s `==` on f64 would let −0.0 equal 0.0: compare bits.
                    (Ok(parallel), Ok(alone)) => assert!(
                        same_bits(parallel, alone),
                        "run {index}, {threads} threads: the batch run differs"
                    ),
                    (Err(parallel), Err(alone)) => {
                        assert_eq!(parallel.to_string(), alone.to_string())
                    }
                    _ => panic!("run {index}, {threads} threads: one failed, one did not"),
                }
            }
        }
        assert!(matches!(
            sequential[4],
            Err(SimulationError::UnstableStep { .. })
        ));
    }

    #[test]
    fn a_reduced_batch_gives_the_reduced_sequential_runs_in_input_order() {
        let model = ModalModel::new(&Spec::paper().with_modes_per_link(1).expect("1 mode"))
            .expect("mode shapes");
        let arm = GeneratedModes1::arm(&model).expect("1 mode per link");
        let torque = Torque::BangBang {
            amplitude: vec![0.1, -0.1],
            width: 0.25,
        };
        // Runs of different lengths, so that the threads finish them out of order.
        let runs: Vec<BatchRun<'_, 4, GeneratedModes1>> = [1.0, 0.2, 0.6, 0.1, 0.8, 0.3]
            .iter()
            .map(|&duration| BatchRun {
                arm: &arm,
                torque: &torque,
                q0: [0.0; 4],
                qd0: [0.0; 4],
                options: SimulationOptions::new(1e-3, duration),
            })
            .collect();
        // The reduction: the sample count and the bits of the final θ2.
        let reduce = |result: Result<Trajectory<4>, SimulationError>| {
            let run = result.expect("a stable run");
            (run.len(), run.q[run.len() - 1][1].to_bits())
        };
        let sequential: Vec<_> = runs.iter().map(|run| reduce(run.run())).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a thread pool");
        let batch = pool.install(|| simulate_batch_with(&runs, reduce));
        assert_eq!(batch, sequential);
        assert_eq!(
            batch
                .iter()
                .map(|(samples, _)| *samples)
                .collect::<Vec<_>>(),
            [1001, 201, 601, 101, 801, 301]
        );
    }

    fn same_bits<const DOF: usize>(a: &Trajectory<DOF>, b: &Trajectory<DOF>) -> bool {
        fn bits<'a>(values: impl Iterator<Item = &'a f64>) -> Vec<u64> {
            values.map(|v| v.to_bits()).collect()
        }
        a.step.to_bits() == b.step.to_bits()
            && bits(a.time.iter()) == bits(b.time.iter())
            && bits(a.q.iter().flatten()) == bits(b.q.iter().flatten())
            && bits(a.qd.iter().flatten()) == bits(b.qd.iter().flatten())
            && bits(a.torque.iter().flatten()) == bits(b.torque.iter().flatten())
            && bits(a.tip_acceleration.iter().flatten())
                == bits(b.tip_acceleration.iter().flatten())
            && bits(a.energy.iter()) == bits(b.energy.iter())
    }
}
