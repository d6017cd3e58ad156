//! Tables II and III of a [`Reproduction`] as Markdown and CSV, beside the paper's values
//! with the differences `reproduced − paper`, the whole result as JSON, and a terminal
//! summary. Markdown rounds for reading (times to 1 ms, overshoot to 0.01 %, frequencies to
//! 0.01 Hz); CSV and JSON keep full precision.

use std::fmt::Write;

use serde::Serialize;

use super::{ModeAnswer, PresetReproduction, Reproduction};

/// A value with `decimals` decimals, or `—` if absent.
pub(crate) fn fixed(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "—".to_string(), |v| format!("{v:.decimals$}"))
}

/// A signed difference with `decimals` decimals, or `—`.
fn signed(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "—".to_string(), |v| format!("{v:+.decimals$}"))
}

/// A CSV field: the shortest round-trip decimal form, or empty.
fn csv_number(value: Option<f64>) -> String {
    value.map_or_else(String::new, |v| format!("{v}"))
}

/// `a − b` when both exist.
fn difference(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? - b?)
}

/// Payload in grams for display (the sweep's payloads are whole grams).
pub(crate) fn grams(payload_kg: f64) -> String {
    let g = payload_kg * 1e3;
    if (g - g.round()).abs() < 1e-9 {
        format!("{}", g.round())
    } else {
        format!("{g}")
    }
}

/// The paper's value of a mode, if any.
fn paper_of(mode: &ModeAnswer) -> Option<f64> {
    mode.paper_hz
}

/// Table II as Markdown: per preset, per link and payload, the final angle and the three
/// metrics, paper / reproduced / difference.
pub fn table2_markdown(reproduction: &Reproduction) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Table II — step-response specifications of θ1(t), θ2(t)\n"
    );
    let _ = writeln!(
        out,
        "MATLAB `stepinfo` definitions with y_f = θ_i({} s): rise time 10–90 % of y_f, \
         settling time the last exit from the ±2 % band, overshoot 100 (max θ/y_f − 1) %. \
         Δ = reproduced − paper. Link 1's final angle is small and not a steady state, so its \
         metrics are ill-conditioned: read them with the final angle.\n",
        reproduction.experiment.duration
    );
    for preset in &reproduction.presets {
        let _ = writeln!(out, "## Tip loads `{}`\n", preset.preset);
        let _ = writeln!(
            out,
            "| link | payload (g) | θ_i(end) (rad) | rise paper (s) | rise (s) | Δ rise (s) | \
             settling paper (s) | settling (s) | Δ settling (s) | overshoot paper (%) | \
             overshoot (%) | Δ overshoot (%) |"
        );
        let _ = writeln!(
            out,
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        for link in 0..super::LINKS {
            for run in &preset.runs {
                let result = &run.links[link];
                let steps = &result.steps;
                let paper = result.paper_steps;
                let _ = writeln!(
                    out,
                    "| {} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    link + 1,
                    grams(run.payload_kg),
                    steps.final_angle_rad,
                    fixed(paper.map(|p| p.rise_time_s), 3),
                    fixed(steps.rise_time_s, 3),
                    signed(
                        difference(steps.rise_time_s, paper.map(|p| p.rise_time_s)),
                        3
                    ),
                    fixed(paper.map(|p| p.settling_time_s), 3),
                    fixed(steps.settling_time_s, 3),
                    signed(
                        difference(steps.settling_time_s, paper.map(|p| p.settling_time_s)),
                        3
                    ),
                    fixed(paper.map(|p| p.overshoot_percent), 2),
                    fixed(steps.overshoot_percent, 2),
                    signed(
                        difference(steps.overshoot_percent, paper.map(|p| p.overshoot_percent)),
                        2
                    ),
                );
            }
        }
        out.push('\n');
    }
    out
}

/// Table II as CSV, one row per preset, payload and link.
pub fn table2_csv(reproduction: &Reproduction) -> String {
    let mut out = String::from(
        "tip_loads,payload_g,link,final_angle_rad,rise_time_s,paper_rise_time_s,\
         rise_time_difference_s,settling_time_s,paper_settling_time_s,\
         settling_time_difference_s,overshoot_percent,paper_overshoot_percent,\
         overshoot_difference_percent\n",
    );
    for preset in &reproduction.presets {
        for link in 0..super::LINKS {
            for run in &preset.runs {
                let result = &run.links[link];
                let steps = &result.steps;
                let paper = result.paper_steps;
                let paper_rise = paper.map(|p| p.rise_time_s);
                let paper_settling = paper.map(|p| p.settling_time_s);
                let paper_overshoot = paper.map(|p| p.overshoot_percent);
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    preset.preset,
                    grams(run.payload_kg),
                    link + 1,
                    steps.final_angle_rad,
                    csv_number(steps.rise_time_s),
                    csv_number(paper_rise),
                    csv_number(difference(steps.rise_time_s, paper_rise)),
                    csv_number(steps.settling_time_s),
                    csv_number(paper_settling),
                    csv_number(difference(steps.settling_time_s, paper_settling)),
                    csv_number(steps.overshoot_percent),
                    csv_number(paper_overshoot),
                    csv_number(difference(steps.overshoot_percent, paper_overshoot)),
                );
            }
        }
    }
    out
}

/// The legend of Table III: which column is which estimate.
fn table3_legend(reproduction: &Reproduction) -> String {
    let settings = &reproduction.spectrum;
    format!(
        "Which number is which:\n\n\
         - **paper**: Table III as printed (whole Hz).\n\
         - **reproduced**: the reproduction's answer — the peak of the end-point acceleration's \
         PSD *normalised by the input's PSD* (P_a/P_τ at the bang-bang lobe centres \
         (k + ½)/w, where the input has its energy) nearest the linearised frequency of the \
         mode, if within max(1/w, {:.0} %) and not nearer to another mode's linearised frequency;          `—`: not resolved. Δ = reproduced − paper.\n\
         - **linearised**: natural frequency of the arm linearised at rest at Q = 0, hubs free \
         (undamped f_n; damped f_d and damping ratio ζ of the same mode, `overdamped` if it \
         does not oscillate). The coupled modes are attributed to the link that stores most \
         of their strain energy; within a link they are numbered by frequency.\n\
         - **free decay**: peak of the PSD of the record after the input ends (t ≥ 2w), \
         chosen by the same rule.\n\
         - **raw PSD peaks**: the {} tallest peaks of the un-normalised PSD of a_i over \
         the whole record. These are mostly the lobes of the input's own spectrum, which has \
         double zeros at every multiple of 1/w = {} Hz; they are listed, not matched.\n\n\
         PSD: periodogram of the {} s record, rectangular window, mean removed, zero-padded; \
         peaks by prominence ≥ {} decade, parabolic interpolation in log.\n",
        100.0 * settings.match_relative_tolerance,
        settings.raw_peak_count,
        1.0 / bang_bang_width(reproduction).unwrap_or(f64::NAN),
        reproduction.experiment.duration,
        settings.min_prominence_decades,
    )
}

/// The bang-bang half-width `w` of the experiment, s.
fn bang_bang_width(reproduction: &Reproduction) -> Option<f64> {
    match reproduction.experiment.torque {
        model_spec::Torque::BangBang { width, .. } => Some(width),
        _ => None,
    }
}

/// The frequencies of a peak list, comma-separated with 2 decimals.
fn peak_list(peaks: &[super::spectra::SpectralPeak]) -> String {
    if peaks.is_empty() {
        return "—".to_string();
    }
    peaks
        .iter()
        .map(|p| format!("{:.2}", p.frequency_hz))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Table III of one preset as Markdown rows (no heading).
fn table3_preset_markdown(preset: &PresetReproduction, out: &mut String) {
    let _ = writeln!(
        out,
        "| link | mode | payload (g) | paper (Hz) | reproduced (Hz) | Δ (Hz) | linearised f_n (Hz) | \
         f_d (Hz) | ζ | free decay (Hz) |"
    );
    let _ = writeln!(out, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    let modes = preset
        .runs
        .first()
        .map_or(0, |run| run.links[0].modes.len());
    for link in 0..super::LINKS {
        for mode in 0..modes {
            for run in &preset.runs {
                let answer = &run.links[link].modes[mode];
                let linear = answer.linearised.as_ref();
                let (damped, ratio) = match linear {
                    Some(l) if l.damped_hz.is_none() => ("overdamped".to_string(), "—".to_string()),
                    _ => (
                        fixed(linear.and_then(|l| l.damped_hz), 2),
                        fixed(linear.and_then(|l| l.damping_ratio), 3),
                    ),
                };
                let _ = writeln!(
                    out,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    link + 1,
                    mode + 1,
                    grams(run.payload_kg),
                    fixed(paper_of(answer), 0),
                    fixed(answer.normalised_peak_hz, 2),
                    signed(difference(answer.normalised_peak_hz, paper_of(answer)), 2),
                    fixed(linear.map(|l| l.natural_hz), 2),
                    damped,
                    ratio,
                    fixed(answer.free_decay_peak_hz, 2),
                );
            }
        }
    }
    out.push('\n');
    let _ = writeln!(
        out,
        "Spectral peaks and all linearised frequencies (Hz):\n\n\
         | link | payload (g) | raw PSD peaks | normalised-spectrum peaks | free-decay peaks | \
         hubs free f_n (all, at Q = 0) | hubs clamped f_n | hubs free f_n at Q(end) |"
    );
    let _ = writeln!(out, "|---|---:|---|---|---|---|---|---|");
    let list = |values: &[f64]| {
        values
            .iter()
            .map(|f| format!("{f:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for link in 0..super::LINKS {
        for run in &preset.runs {
            let spectra = &run.links[link].spectra;
            let free: Vec<f64> = run
                .linear_at_rest
                .hubs_free
                .iter()
                .map(|m| m.natural_hz)
                .collect();
            let at_final: Vec<f64> = run
                .linear_at_final
                .hubs_free
                .iter()
                .map(|m| m.natural_hz)
                .collect();
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                link + 1,
                grams(run.payload_kg),
                peak_list(&spectra.raw_peaks),
                peak_list(&spectra.normalised_peaks),
                peak_list(&spectra.free_decay_peaks),
                list(&free),
                list(&run.linear_at_rest.hubs_clamped_hz),
                list(&at_final),
            );
        }
    }
    out.push('\n');
}

/// Table III as Markdown: per preset, the answer per link and mode beside the paper's value,
/// the linearised and free-decay frequencies, then every peak list.
pub fn table3_markdown(reproduction: &Reproduction) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Table III — resonance frequencies of the end-point accelerations\n"
    );
    out.push_str(&table3_legend(reproduction));
    out.push('\n');
    for preset in &reproduction.presets {
        let _ = writeln!(out, "## Tip loads `{}`\n", preset.preset);
        table3_preset_markdown(preset, &mut out);
    }
    out
}

/// Table III as CSV, one row per preset, payload, link and mode; the raw PSD peaks of the
/// link are `;`-separated.
pub fn table3_csv(reproduction: &Reproduction) -> String {
    let mut out = String::from(
        "tip_loads,payload_g,link,mode,paper_hz,reproduced_hz,difference_hz,\
         linearised_natural_hz,linearised_damped_hz,damping_ratio,strain_energy_share_link1,\
         free_decay_peak_hz,raw_psd_peaks_hz,normalised_peaks_hz\n",
    );
    let joined = |peaks: &[super::spectra::SpectralPeak]| {
        peaks
            .iter()
            .map(|p| format!("{}", p.frequency_hz))
            .collect::<Vec<_>>()
            .join(";")
    };
    for preset in &reproduction.presets {
        for run in &preset.runs {
            for (link, result) in run.links.iter().enumerate() {
                for answer in &result.modes {
                    let linear = answer.linearised.as_ref();
                    let _ = writeln!(
                        out,
                        "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                        preset.preset,
                        grams(run.payload_kg),
                        link + 1,
                        answer.mode + 1,
                        csv_number(answer.paper_hz),
                        csv_number(answer.normalised_peak_hz),
                        csv_number(difference(answer.normalised_peak_hz, answer.paper_hz)),
                        csv_number(linear.map(|l| l.natural_hz)),
                        csv_number(linear.and_then(|l| l.damped_hz)),
                        csv_number(linear.and_then(|l| l.damping_ratio)),
                        csv_number(linear.map(|l| l.strain_energy_share[0])),
                        csv_number(answer.free_decay_peak_hz),
                        joined(&result.spectra.raw_peaks),
                        joined(&result.spectra.normalised_peaks),
                    );
                }
            }
        }
    }
    out
}

/// What `results.json` holds besides the reproduction itself.
#[derive(Debug, Serialize)]
struct ResultsDocument<'a> {
    /// What each Table III estimate is.
    estimates: Estimates,
    /// Wall time of the whole command, s.
    wall_time_s: f64,
    /// Wall time of the simulations and analyses, s.
    compute_time_s: f64,
    /// Every number of the reproduction.
    reproduction: &'a Reproduction,
}

#[derive(Debug, Serialize)]
struct Estimates {
    raw_peaks: &'static str,
    normalised_peaks: &'static str,
    normalised_peak_hz: &'static str,
    free_decay_peaks: &'static str,
    linear_at_rest: &'static str,
    linear_at_final: &'static str,
}

/// `results.json`: every number of the reproduction, with the wall and compute times (s).
pub fn results_json(
    reproduction: &Reproduction,
    wall_time_s: f64,
    compute_time_s: f64,
) -> serde_json::Result<String> {
    let document = ResultsDocument {
        estimates: Estimates {
            raw_peaks: "tallest peaks of the raw PSD of a_i over the whole record \
                        (mostly lobes of the bang-bang input's spectrum)",
            normalised_peaks: "peaks of P_a / P_tau at the input's lobe centres (k + 1/2)/w",
            normalised_peak_hz: "the reproduction's Table III answer: the normalised peak \
                                 nearest the mode's linearised natural frequency",
            free_decay_peaks: "peaks of the PSD of a_i for t >= 2w (no input)",
            linear_at_rest: "linearised at rest at Q = 0, hubs free and clamped; modes \
                             attributed to links by strain energy",
            linear_at_final: "linearised at rest at the final configuration Q(end)",
        },
        wall_time_s,
        compute_time_s,
        reproduction,
    };
    serde_json::to_string_pretty(&document)
}

/// A short summary for the terminal: per preset the Table II and Table III answers beside
/// the paper's.
pub fn terminal_summary(reproduction: &Reproduction) -> String {
    let mut out = String::new();
    for preset in &reproduction.presets {
        let _ = writeln!(out, "tip loads `{}`:", preset.preset);
        let _ = writeln!(
            out,
            "  Table II  (reproduced / paper)   rise (s)        settling (s)    overshoot (%)   θ(end) (rad)"
        );
        for link in 0..super::LINKS {
            for run in &preset.runs {
                let result = &run.links[link];
                let steps = &result.steps;
                let paper = result.paper_steps;
                let _ = writeln!(
                    out,
                    "    link {} {:>5} g              {:>6} / {:<6}  {:>6} / {:<6}  {:>6} / {:<6}  {:>9.4}",
                    link + 1,
                    grams(run.payload_kg),
                    fixed(steps.rise_time_s, 3),
                    fixed(paper.map(|p| p.rise_time_s), 3),
                    fixed(steps.settling_time_s, 3),
                    fixed(paper.map(|p| p.settling_time_s), 3),
                    fixed(steps.overshoot_percent, 2),
                    fixed(paper.map(|p| p.overshoot_percent), 2),
                    steps.final_angle_rad,
                );
            }
        }
        let _ = writeln!(out, "  Table III (reproduced / paper; linearised f_n), Hz");
        for link in 0..super::LINKS {
            for run in &preset.runs {
                let modes: Vec<String> = run.links[link]
                    .modes
                    .iter()
                    .map(|answer| {
                        format!(
                            "mode {}: {:>6} / {:<3} ({:>6})",
                            answer.mode + 1,
                            fixed(answer.normalised_peak_hz, 2),
                            fixed(answer.paper_hz, 0),
                            fixed(answer.linearised.as_ref().map(|l| l.natural_hz), 2),
                        )
                    })
                    .collect();
                let _ = writeln!(
                    out,
                    "    link {} {:>5} g   {}",
                    link + 1,
                    grams(run.payload_kg),
                    modes.join("   ")
                );
            }
        }
    }
    out
}
