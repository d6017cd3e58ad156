//! The reproduced Tables II and III and the linearised modal frequencies of the paper's
//! experiment, for every tip-load preset, pinned by named insta snapshots
//! (`tests/snapshots/reproduce__*.snap`). Every float is rounded to 4 significant digits by
//! [`sig4`], so a snapshot changes only when a result does, not with round-off.
//!
//! Update after an intended change with `INSTA_UPDATE=always cargo test -p validate --test
//! reproduce`, then review the diff of the `.snap` files; in CI (`CI=true`) a mismatch fails.

use std::fmt::Write;
use std::sync::OnceLock;

use model_spec::{DampingSpec, Experiment, Spec, TipLoadPreset};
use validate::model::lti::ModelKind;
use validate::paper::{reproduce, PresetReproduction, Reproduction, ReproductionOptions};
use validate::studies::variants::{compare_variants, damping_label, VariantStudy};

/// The reproduction of the embedded paper experiment on the embedded paper spec, run once.
fn reproduction() -> &'static Reproduction {
    static REPRODUCTION: OnceLock<Reproduction> = OnceLock::new();
    REPRODUCTION.get_or_init(|| {
        reproduce(
            &Experiment::paper(),
            &Spec::paper(),
            &ReproductionOptions::default(),
        )
        .expect("the paper's experiment runs")
    })
}

/// The variant study (`flexarm reproduce --variants`) on the embedded experiment and spec, run
/// once.
fn variants() -> &'static VariantStudy {
    static VARIANTS: OnceLock<VariantStudy> = OnceLock::new();
    VARIANTS.get_or_init(|| {
        compare_variants(&Experiment::paper(), &Spec::paper(), None).expect("every variant runs")
    })
}

fn preset(preset: TipLoadPreset) -> &'static PresetReproduction {
    reproduction()
        .presets
        .iter()
        .find(|p| p.preset == preset)
        .expect("every preset is reproduced")
}

/// `x` rounded to 4 significant digits, in plain decimal notation.
fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{x:.decimals$}");
    // Round-off can make a value print as −0.
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// A payload in whole grams.
fn grams(payload_kg: f64) -> String {
    format!("{:.0}", payload_kg * 1e3)
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), sig4)
}

fn list(values: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = values.into_iter().map(sig4).collect();
    format!("[{}]", items.join(", "))
}

fn table2_text(preset: &PresetReproduction) -> String {
    let mut out = String::from(
        "link payload_g | final_angle_rad rise_time_s settling_time_s overshoot_percent\n",
    );
    for link in 0..2 {
        for run in &preset.runs {
            let steps = &run.links[link].steps;
            let _ = writeln!(
                out,
                "{} {} | {} {} {} {}",
                link + 1,
                grams(run.payload_kg),
                sig4(steps.final_angle_rad),
                opt(steps.rise_time_s),
                opt(steps.settling_time_s),
                opt(steps.overshoot_percent),
            );
        }
    }
    out
}

fn table3_text(preset: &PresetReproduction) -> String {
    let mut out = String::from(
        "link mode payload_g | reproduced_hz natural_hz damped_hz damping_ratio free_decay_hz\n",
    );
    for link in 0..2 {
        for mode in 0..2 {
            for run in &preset.runs {
                let answer = &run.links[link].modes[mode];
                let linear = answer.linearised.as_ref();
                let _ = writeln!(
                    out,
                    "{} {} {} | {} {} {} {} {}",
                    link + 1,
                    mode + 1,
                    grams(run.payload_kg),
                    opt(answer.normalised_peak_hz),
                    opt(linear.map(|l| l.natural_hz)),
                    opt(linear.and_then(|l| l.damped_hz)),
                    opt(linear.and_then(|l| l.damping_ratio)),
                    opt(answer.free_decay_peak_hz),
                );
            }
        }
    }
    out.push_str("link payload_g | raw_psd_peaks_hz normalised_peaks_hz free_decay_peaks_hz\n");
    for link in 0..2 {
        for run in &preset.runs {
            let spectra = &run.links[link].spectra;
            let _ = writeln!(
                out,
                "{} {} | {} {} {}",
                link + 1,
                grams(run.payload_kg),
                list(spectra.raw_peaks.iter().map(|p| p.frequency_hz)),
                list(spectra.normalised_peaks.iter().map(|p| p.frequency_hz)),
                list(spectra.free_decay_peaks.iter().map(|p| p.frequency_hz)),
            );
        }
    }
    out
}

fn modal_text(preset: &PresetReproduction) -> String {
    let mut out = String::from(
        "payload_g | hubs_free_natural_hz (link) | hubs_free_damped_hz | damping_ratio | \
         hubs_clamped_hz | max_stable_step_s\n",
    );
    for run in &preset.runs {
        let linear = &run.linear_at_rest;
        let natural: Vec<String> = linear
            .hubs_free
            .iter()
            .map(|m| format!("{} ({})", sig4(m.natural_hz), m.link + 1))
            .collect();
        let _ = writeln!(
            out,
            "{} | [{}] | {} | {} | {} | {}",
            grams(run.payload_kg),
            natural.join(", "),
            list(linear.hubs_free_damped_hz.iter().copied()),
            list(linear.hubs_free_damping_ratio.iter().copied()),
            list(linear.hubs_clamped_hz.iter().copied()),
            sig4(linear.max_stable_step_s),
        );
    }
    out
}

fn variants_text(study: &VariantStudy) -> String {
    let mut out = String::from(
        "model damping preset | mean_rel_error median_rel_error compared missing trends steps | \
         directions (link 1 rise settling overshoot, link 2 ...)\n",
    );
    for score in &study.variants {
        let (steps, steps_compared) = score.steps_reproduced();
        let arrows: Vec<&str> = score.trends.iter().map(|t| t.reproduced.arrow()).collect();
        let _ = writeln!(
            out,
            "{} {} {} | {} {} {} {} {}/{} {}/{} | {}",
            score.variant.model,
            damping_label(score.variant.damping).replace(' ', ""),
            score.variant.preset,
            sig4(score.mean_relative_error),
            sig4(score.median_relative_error),
            score.compared,
            score.missing,
            score.trends_reproduced(),
            score.trends.len(),
            steps,
            steps_compared,
            arrows.join(" "),
        );
    }
    let paper: Vec<&str> = study.variants[0]
        .trends
        .iter()
        .map(|t| t.paper.arrow())
        .collect();
    let _ = writeln!(out, "paper directions | {}", paper.join(" "));
    let best = study.best();
    let _ = writeln!(
        out,
        "best: {} {} {}",
        best.variant.model,
        damping_label(best.variant.damping).replace(' ', ""),
        best.variant.preset
    );
    out
}

#[test]
fn variant_table() {
    insta::assert_snapshot!("variants", variants_text(variants()));
}

#[test]
fn the_papers_variant_of_the_study_is_the_reproduction() {
    // full, d = 0.1 √K, physical: exactly the runs of the ordinary reproduction.
    let score = variants()
        .variants
        .iter()
        .find(|s| {
            s.variant.model == ModelKind::Full
                && s.variant.damping == DampingSpec::SqrtStiffnessFactor(0.1)
                && s.variant.preset == TipLoadPreset::Physical
        })
        .expect("the paper's variant is in the study");
    let physical = preset(TipLoadPreset::Physical);
    for row in &score.table2 {
        let run = physical
            .runs
            .iter()
            .find(|r| r.payload_kg == row.payload_kg)
            .expect("same payloads");
        assert_eq!(row.reproduced, run.links[row.link].steps);
    }
    assert_eq!(variants().variants.len(), 2 * 2 * TipLoadPreset::ALL.len());
}

#[test]
fn every_variant_is_scored_on_all_36_metrics_or_says_which_are_missing() {
    for score in &variants().variants {
        assert_eq!(score.compared + score.missing, 36, "{:?}", score.variant);
        assert_eq!(score.trends.len(), 6);
        assert!(score.mean_relative_error.is_finite());
    }
}

#[test]
fn the_linearised_model_has_the_full_models_modes_at_rest() {
    // Same M(0), K and D: the linearisation at Q = 0 of either model is the same.
    let options = ReproductionOptions {
        presets: vec![TipLoadPreset::Physical],
        model: ModelKind::Linearised,
        ..ReproductionOptions::default()
    };
    let linearised = reproduce(&Experiment::paper(), &Spec::paper(), &options).expect("runs");
    assert_eq!(linearised.model, ModelKind::Linearised);
    for (lin, full) in linearised.presets[0]
        .runs
        .iter()
        .zip(&preset(TipLoadPreset::Physical).runs)
    {
        assert_eq!(lin.linear_at_rest, full.linear_at_rest);
        // The runs themselves differ: the bias and M(Q) act in the full model only.
        assert_ne!(lin.final_coordinates, full.final_coordinates);
    }
}

#[test]
fn table2_physical() {
    insta::assert_snapshot!(
        "table2_physical",
        table2_text(preset(TipLoadPreset::Physical))
    );
}

#[test]
fn table2_as_printed() {
    insta::assert_snapshot!(
        "table2_as_printed",
        table2_text(preset(TipLoadPreset::AsPrinted))
    );
}

#[test]
fn table3_physical() {
    insta::assert_snapshot!(
        "table3_physical",
        table3_text(preset(TipLoadPreset::Physical))
    );
}

#[test]
fn table3_as_printed() {
    insta::assert_snapshot!(
        "table3_as_printed",
        table3_text(preset(TipLoadPreset::AsPrinted))
    );
}

#[test]
fn modal_frequencies_physical() {
    insta::assert_snapshot!(
        "modal_frequencies_physical",
        modal_text(preset(TipLoadPreset::Physical))
    );
}

#[test]
fn modal_frequencies_as_printed() {
    insta::assert_snapshot!(
        "modal_frequencies_as_printed",
        modal_text(preset(TipLoadPreset::AsPrinted))
    );
}

#[test]
fn table2_hinged() {
    insta::assert_snapshot!("table2_hinged", table2_text(preset(TipLoadPreset::Hinged)));
}

#[test]
fn table3_hinged() {
    insta::assert_snapshot!("table3_hinged", table3_text(preset(TipLoadPreset::Hinged)));
}

#[test]
fn modal_frequencies_hinged() {
    insta::assert_snapshot!(
        "modal_frequencies_hinged",
        modal_text(preset(TipLoadPreset::Hinged))
    );
}

#[test]
fn sig4_keeps_four_significant_digits() {
    assert_eq!(sig4(1.179_417_756), "1.179");
    assert_eq!(sig4(0.034_818_910_7), "0.03482");
    assert_eq!(sig4(112.242_451_8), "112.2");
    assert_eq!(sig4(-0.000_000_01), "-0.00000001000");
    assert_eq!(sig4(20.000_000_000_000_004), "20.00");
}

#[test]
fn every_payload_row_carries_the_papers_values() {
    for preset in &reproduction().presets {
        assert_eq!(preset.runs.len(), 6);
        for run in &preset.runs {
            for link in &run.links {
                assert!(link.paper_steps.is_some(), "{} kg", run.payload_kg);
                assert!(link.modes.iter().all(|m| m.paper_hz.is_some()));
            }
        }
    }
}

#[test]
fn every_linearised_mode_is_attributed_to_one_link_two_modes_each() {
    for preset in &reproduction().presets {
        for run in &preset.runs {
            for link in 0..2 {
                for mode in 0..2 {
                    assert!(
                        run.linear_at_rest.mode_of(link, mode).is_some(),
                        "{} {} kg: link {link} mode {mode}",
                        preset.preset,
                        run.payload_kg
                    );
                }
            }
        }
    }
}

#[test]
fn link_two_first_mode_is_resolved_in_the_normalised_spectrum_for_every_payload() {
    // The clearest resonance of the experiment: a lightly damped mode (ζ ≈ 0.2–0.4) that
    // the input excites, seen in link 2's end-point acceleration.
    for preset in &reproduction().presets {
        for run in &preset.runs {
            let answer = &run.links[1].modes[0];
            let natural = answer.linearised.as_ref().expect("attributed").natural_hz;
            let peak = answer.normalised_peak_hz.expect("resolved");
            assert!(
                (peak - natural).abs() < 0.15 * natural,
                "{} {} kg: peak {peak} Hz, linearised {natural} Hz",
                preset.preset,
                run.payload_kg
            );
        }
    }
}

#[test]
fn energy_does_not_grow_once_the_torque_is_off() {
    // After t = 2w only damping acts: T + U may only decrease (to RK4's accuracy).
    for preset in &reproduction().presets {
        for run in &preset.runs {
            assert!(
                run.energy_growth_after_input < 1e-9,
                "{} {} kg: relative growth {}",
                preset.preset,
                run.payload_kg,
                run.energy_growth_after_input
            );
        }
    }
}

#[test]
fn the_reproduction_does_not_depend_on_the_thread_count() {
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let options = ReproductionOptions {
        presets: vec![TipLoadPreset::Physical],
        ..ReproductionOptions::default()
    };
    let sequential = single
        .install(|| reproduce(&Experiment::paper(), &Spec::paper(), &options))
        .expect("runs");
    assert_eq!(&sequential.presets[0], preset(TipLoadPreset::Physical));
}
