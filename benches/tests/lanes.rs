//! The SIMD-lanes experiment (`benches::lanes`) reproduces, lane by lane and bit for bit, the
//! lone `validate::simulate` runs with state-only outputs, and falls back to them when a lane
//! fails, so that the error still names the time and the cause.

use benches::lanes::{simulate_lanes, LaneRun};
use benches::{paper_model, paper_run};
use model_spec::Torque;
use validate::model::generated::GeneratedModes2;
use validate::simulate::{simulate, Outputs, SimulationOptions, Trajectory};

fn bits(run: &Trajectory<6>) -> Vec<u64> {
    let states = run.q.iter().chain(&run.qd).flatten();
    let torques = run.torque.iter().flatten();
    run.time
        .iter()
        .chain(states)
        .chain(torques)
        .map(|v| v.to_bits())
        .collect()
}

fn four_runs() -> [LaneRun; 4] {
    let (paper, _) = paper_run(None);
    [
        LaneRun {
            torque: paper,
            q0: [0.0; 6],
            qd0: [0.0; 6],
        },
        LaneRun {
            torque: Torque::BangBang {
                amplitude: vec![0.3, -0.1],
                width: 0.7,
            },
            q0: [0.2, -0.3, 1e-3, 0.0, -2e-3, 0.0],
            qd0: [0.0; 6],
        },
        LaneRun {
            torque: Torque::Step {
                amplitude: vec![-0.05, 0.1],
            },
            q0: [0.0; 6],
            qd0: [1.0, -0.5, 0.0, 0.01, 0.0, 0.0],
        },
        LaneRun {
            torque: Torque::Zero,
            q0: [1.0, 2.0, 0.0, 0.0, 0.0, 0.0],
            qd0: [0.0; 6],
        },
    ]
}

#[test]
fn each_lane_gives_the_bits_of_its_lone_run() {
    let model = paper_model(2).expect("model");
    let arm = GeneratedModes2::arm(&model).expect("2 modes");
    let options = SimulationOptions::new(1e-3, 2.0).with_outputs(Outputs::State);
    let runs = four_runs();
    let lanes = simulate_lanes(&arm, &runs, &options);
    for (lane, (result, run)) in lanes.iter().zip(&runs).enumerate() {
        let lane_run = result.as_ref().expect("the lane's run completes");
        let alone =
            simulate(&arm, &run.torque, run.q0, run.qd0, &options).expect("the lone run completes");
        assert_eq!(lane_run.len(), 2001);
        assert!(
            bits(lane_run) == bits(&alone),
            "lane {lane} differs from its lone run"
        );
    }
    // The runs really differ, so no lane could pass by copying another.
    let finals: Vec<_> = lanes
        .iter()
        .map(|r| r.as_ref().expect("run").q[2000][0])
        .collect();
    assert!(finals.windows(2).all(|w| w[0] != w[1]), "{finals:?}");
}

#[test]
fn a_failing_lane_gives_the_errors_of_the_lone_runs() {
    let model = paper_model(2).expect("model");
    let arm = GeneratedModes2::arm(&model).expect("2 modes");
    // A huge hub torque in lane 3 drives the state out of bounds.
    let mut runs = four_runs();
    runs[3].torque = Torque::Step {
        amplitude: vec![1e9, 0.0],
    };
    let options = SimulationOptions::new(1e-3, 1.0).with_outputs(Outputs::State);
    let lanes = simulate_lanes(&arm, &runs, &options);
    for (result, run) in lanes.iter().zip(&runs) {
        let alone = simulate(&arm, &run.torque, run.q0, run.qd0, &options);
        match (result, alone) {
            (Ok(lane), Ok(alone)) => assert!(bits(lane) == bits(&alone)),
            (Err(lane), Err(alone)) => assert_eq!(lane.to_string(), alone.to_string()),
            _ => panic!("the lane and the lone run disagree on failing"),
        }
    }
    assert!(lanes[3].is_err(), "the driven lane must fail");
    assert!(lanes[..3].iter().all(Result::is_ok));
}
