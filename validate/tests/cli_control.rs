//! `flexarm shape`, `flexarm robustness` and `flexarm simulate --json` with a `[shaper]` run
//! as programs: the shaper's impulses sum to 1 in ascending time from 0 and cancel the modes
//! `flexarm modal` reports; the shaped experiment leaves less vibration than the unshaped
//! one over the same window; bad input exits with 2 naming the option or field.

mod common;
use common::{flexarm, json, numbers};

#[test]
fn shape_json_has_impulses_summing_to_one_ascending_from_zero() {
    let shaper = json(&["shape", "--shaper", "zvd", "--json"]);
    let impulses = shaper["impulses"].as_array().expect("impulses");
    let times: Vec<f64> = impulses
        .iter()
        .map(|i| i["time_s"].as_f64().unwrap())
        .collect();
    let total: f64 = impulses
        .iter()
        .map(|i| i["amplitude"].as_f64().unwrap())
        .sum();
    assert!((total - 1.0).abs() < 1e-14, "{total}");
    assert_eq!(times[0], 0.0);
    assert!(times.windows(2).all(|pair| pair[0] < pair[1]), "{times:?}");
    assert_eq!(shaper["duration_s"].as_f64(), times.last().copied());
    // Designed on the two lowest hubs-free modes of `flexarm modal`.
    let modal = json(&["modal", "--json"]);
    let damped = numbers(&modal["hubs_free"]["damped_hz"]);
    let designed: Vec<f64> = shaper["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert_eq!(designed, damped[..2].to_vec());
    assert_eq!(shaper["modes"].as_array().unwrap().len(), 2);
}

#[test]
fn a_shaped_experiment_leaves_less_residual_vibration_than_the_bang_bang() {
    let shaped = json(&[
        "simulate",
        "--experiment",
        "model_spec/experiments/shaped_zvd.toml",
        "--duration",
        "3.5",
        "--json",
    ]);
    let window = numbers(&shaped["metrics"]["window_s"]);
    assert_eq!(window, vec![2.76, 3.5]);
    let shaped_rms = numbers(&shaped["metrics"]["end_point_acceleration"]["rms"]);
    let total: f64 = shaped["shaper"]["impulses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["amplitude"].as_f64().unwrap())
        .sum();
    assert!((total - 1.0).abs() < 1e-14);
    let unshaped =
        std::env::temp_dir().join(format!("flexarm_unshaped_{}.toml", std::process::id()));
    std::fs::write(
        &unshaped,
        "name = \"unshaped\"\nduration = 3.5\nstep = 0.001\npayloads_kg = [0.06]\n\
         [torque]\nkind = \"bang_bang\"\namplitude = [0.2, 0.2]\nwidth = 1.0\n\
         [residual]\nfrom = 2.76\n",
    )
    .unwrap();
    let plain = json(&[
        "simulate",
        "--experiment",
        unshaped.to_str().unwrap(),
        "--json",
    ]);
    std::fs::remove_file(&unshaped).ok();
    let plain_rms = numbers(&plain["metrics"]["end_point_acceleration"]["rms"]);
    assert!(
        shaped_rms[1] * 10.0 < plain_rms[1],
        "a2: shaped {} against {}",
        shaped_rms[1],
        plain_rms[1]
    );
}

#[test]
fn bad_shaper_and_controller_input_is_a_clear_error() {
    for (args, expected) in [
        (vec!["shape", "--shaper", "zz"], "unknown shaper"),
        (
            vec!["shape", "--shaper", "zv", "--tolerance", "0.1"],
            "--tolerance",
        ),
        (
            vec!["shape", "--shaper", "ei", "--tolerance", "1.5"],
            "--tolerance",
        ),
        (vec!["shape", "--shaper", "zv", "--cancel", "9"], "--cancel"),
        (
            vec!["shape", "--shaper", "zv", "--cancel-modes", "1,1"],
            "--cancel-modes[2]",
        ),
        (vec!["robustness", "--payloads-kg", "-0.1"], "--payloads-kg"),
    ] {
        let output = flexarm(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}
