//! `flexarm reproduce` runs as a program and writes every promised file: the tables as
//! Markdown and CSV beside the paper's values, Figures 2–5 as SVG (with their text) and PNG,
//! and results.json; an experiment that is not bang-bang is refused (exit code 2).

mod common;
use common::flexarm;

use std::path::{Path, PathBuf};

use model_spec::TipLoadPreset;
use serde_json::Value;

/// Every preset is swept: `physical`, `as_printed`, `hinged`.
const PRESETS: usize = TipLoadPreset::ALL.len();

fn temporary_directory(name: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("flexarm_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&path);
    path
}

fn read(directory: &Path, name: &str) -> String {
    std::fs::read_to_string(directory.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn reproduce_writes_tables_figures_and_results() {
    let out = temporary_directory("reproduce");
    let output = flexarm(&["reproduce", "--out", out.to_str().unwrap()]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary = String::from_utf8_lossy(&output.stdout);
    for text in [
        "tip loads `physical`",
        "tip loads `as_printed`",
        "tip loads `hinged`",
        "Table II",
        "Table III",
    ] {
        assert!(summary.contains(text), "summary lacks {text}: {summary}");
    }

    let table2 = read(&out, "table2.csv");
    let mut lines = table2.lines();
    assert_eq!(
        lines.next(),
        Some(
            "tip_loads,payload_g,link,final_angle_rad,rise_time_s,paper_rise_time_s,\
             rise_time_difference_s,settling_time_s,paper_settling_time_s,\
             settling_time_difference_s,overshoot_percent,paper_overshoot_percent,\
             overshoot_difference_percent"
        )
    );
    assert_eq!(lines.count(), PRESETS * 2 * 6, "presets × links × payloads");
    let table3 = read(&out, "table3.csv");
    assert_eq!(
        table3.lines().count(),
        1 + PRESETS * 6 * 2 * 2,
        "presets × payloads × links × modes"
    );
    for name in ["table2.md", "table3.md"] {
        let markdown = read(&out, name);
        assert!(markdown.contains("## Tip loads `physical`"), "{name}");
        assert!(markdown.contains("## Tip loads `as_printed`"), "{name}");
        assert!(markdown.contains("## Tip loads `hinged`"), "{name}");
    }
    // The paper's first link-1 row stands beside the reproduction.
    assert!(read(&out, "table2.md").contains("| 1 | 0 | "));
    assert!(table2.contains(",0.652,"));

    for stem in ["fig2", "fig3", "fig4", "fig5"] {
        for suffix in ["", "_as_printed", "_hinged"] {
            let svg = read(&out, &format!("{stem}{suffix}.svg"));
            assert!(svg.starts_with("<svg"), "{stem}{suffix}.svg");
            assert!(
                svg.contains("g payload"),
                "{stem}{suffix}.svg has its legend"
            );
            let png = std::fs::read(out.join(format!("{stem}{suffix}.png"))).expect("png");
            assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}{suffix}.png");
        }
    }
    assert!(read(&out, "fig2.svg").contains("Angular position of link 1"));
    assert!(read(&out, "fig5.svg").contains("frequency f (Hz)"));

    let results: Value = serde_json::from_str(&read(&out, "results.json")).expect("JSON");
    let presets = results["reproduction"]["presets"]
        .as_array()
        .expect("presets");
    assert_eq!(presets.len(), PRESETS);
    for preset in presets {
        assert_eq!(preset["runs"].as_array().map(Vec::len), Some(6));
    }
    assert!(results["wall_time_s"].as_f64().is_some_and(|t| t > 0.0));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_torque_that_is_not_bang_bang_is_refused() {
    let directory = temporary_directory("step_experiment");
    std::fs::create_dir_all(&directory).unwrap();
    let experiment = directory.join("step.toml");
    std::fs::write(
        &experiment,
        "name = \"step\"\nduration = 1.0\nstep = 0.001\npayloads_kg = [0.0]\n\
         [torque]\nkind = \"step\"\namplitude = [0.1, 0.1]\n",
    )
    .unwrap();
    let output = flexarm(&[
        "reproduce",
        "--experiment",
        experiment.to_str().unwrap(),
        "--out",
        directory.join("out").to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains("needs a bang-bang torque"), "{stderr}");
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn three_modes_are_refused_at_the_papers_step() {
    let directory = temporary_directory("three_modes");
    let output = flexarm(&[
        "reproduce",
        "--modes",
        "3",
        "--no-figures",
        "--out",
        directory.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("cannot be stable"), "{stderr}");
    let _ = std::fs::remove_dir_all(&directory);
}

/// The paper's experiment with two of its payloads, for the slower variant runs.
fn two_payload_experiment(directory: &Path) -> PathBuf {
    std::fs::create_dir_all(directory).unwrap();
    let experiment = directory.join("two_payloads.toml");
    std::fs::write(
        &experiment,
        "name = \"two payloads\"\nduration = 5.0\nstep = 0.001\npayloads_kg = [0.0, 0.1]\n\
         [torque]\nkind = \"bang_bang\"\namplitude = [0.2, 0.2]\nwidth = 1.0\n",
    )
    .unwrap();
    experiment
}

/// `flexarm reproduce` with `options` on the two-payload experiment, into `<directory>/out`;
/// asserts success and returns the output directory and the standard output.
fn reproduce_two_payloads(directory: &Path, options: &[&str]) -> (PathBuf, String) {
    let experiment = two_payload_experiment(directory);
    let out = directory.join("out");
    let mut args = vec!["reproduce"];
    args.extend_from_slice(options);
    args.extend([
        "--experiment",
        experiment.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let output = flexarm(&args);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    (out, String::from_utf8_lossy(&output.stdout).into_owned())
}

#[test]
fn the_linearised_model_is_reproduced_on_request_and_recorded_in_results() {
    let directory = temporary_directory("reproduce_linearised");
    let (out, stdout) =
        reproduce_two_payloads(&directory, &["--model", "linearised", "--no-figures"]);
    assert!(stdout.contains("linearised model"));
    let results: Value = serde_json::from_str(&read(&out, "results.json")).unwrap();
    assert_eq!(results["reproduction"]["model"], "linearised");
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn variants_are_scored_and_written() {
    let directory = temporary_directory("reproduce_variants");
    let (out, stdout) = reproduce_two_payloads(&directory, &["--variants"]);
    let markdown = read(&out, "variants.md");
    assert_eq!(markdown, stdout[..markdown.len()]);
    for text in [
        "| full | d = 0.1 √K | physical |",
        "| linearised | d = 0.1 √K | hinged |",
    ] {
        assert!(markdown.contains(text), "{text} in\n{markdown}");
    }
    let study: Value = serde_json::from_str(&read(&out, "variants.json")).unwrap();
    let variants = study["variants"].as_array().expect("a list of variants");
    assert_eq!(variants.len(), 2 * 2 * PRESETS);
    // Two payloads, two links, three metrics.
    for variant in variants {
        let scored = variant["compared"].as_u64().unwrap() + variant["missing"].as_u64().unwrap();
        assert_eq!(scored, 12, "{variant}");
    }
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn variants_exclude_a_single_model_or_the_docs_figures() {
    for extra in [["--model", "full"].as_slice(), ["--docs"].as_slice()] {
        let mut args = vec!["reproduce", "--variants"];
        args.extend_from_slice(extra);
        let output = flexarm(&args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains("cannot be used with"), "{stderr}");
    }
}
