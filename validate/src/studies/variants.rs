//! Which model did the paper simulate? Each variant {full, linearised} × {`d = 0.1 √K`,
//! `ζ = 0.05`} × the tip-load presets runs the paper's experiment ([`reproduce`]) and is
//! scored against the paper's Table II (`flexarm reproduce --variants`):
//!
//! - **relative error** `|r − p| / |p|` of each rise time, settling time and overshoot of both
//!   links at every payload the paper lists (36 numbers); a metric the run leaves undefined
//!   (a final angle of exactly zero) is counted as missing, not as an error. The score is
//!   their mean; the median is reported beside it, since a few ill-conditioned link-1 values
//!   can dominate a mean.
//! - **trends**: for each metric and link, the direction of change with payload is the sign of
//!   the least-squares slope over the payloads; a trend is reproduced when the run's sign is
//!   the paper's (6 trends).
//! - **steps**: the direction of each change between consecutive payloads, per metric and link
//!   (5 × 6 = 30 for six payloads); a zero change matches only a zero change.
//!
//! The best variant is the one with the lowest mean relative error. `ζ` is the ratio of every
//! uncoupled assumed mode, `d_ij = 2 ζ ω_ij m_i` (docs/MODEL.md "Damping"), not the damping
//! ratio of a coupled mode of `M(0)`, which also carries the hub and tip loads.

use model_spec::{DampingSpec, Experiment, Spec, TipLoadPreset};
use serde::Serialize;

use crate::model::lti::ModelKind;
use crate::paper::published::PaperStepRow;
use crate::paper::report::{fixed, grams};
use crate::paper::{
    reproduce, PresetReproduction, ReproduceError, ReproductionOptions, StepSummary,
};

/// The damping laws compared: the paper's `d_ij = 0.1 √K_ij`, and a modal ratio of 5 %.
pub const DAMPING_VARIANTS: [DampingSpec; 2] = [
    DampingSpec::SqrtStiffnessFactor(0.1),
    DampingSpec::Ratio(0.05),
];

/// A Table II metric: its name and where a run and the paper keep it.
pub struct Metric {
    /// `rise`, `settling` or `overshoot`.
    pub name: &'static str,
    /// The run's value.
    pub reproduced: fn(&StepSummary) -> Option<f64>,
    /// The paper's value.
    pub paper: fn(&PaperStepRow) -> f64,
}

/// Table II's three metrics, in the paper's column order.
pub const METRICS: [Metric; 3] = [
    Metric {
        name: "rise",
        reproduced: |s| s.rise_time_s,
        paper: |p| p.rise_time_s,
    },
    Metric {
        name: "settling",
        reproduced: |s| s.settling_time_s,
        paper: |p| p.settling_time_s,
    },
    Metric {
        name: "overshoot",
        reproduced: |s| s.overshoot_percent,
        paper: |p| p.overshoot_percent,
    },
];

/// One variant of the model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Variant {
    /// Full or linearised equations of motion.
    pub model: ModelKind,
    /// The damping law.
    pub damping: DampingSpec,
    /// The tip-load preset of the mode shapes.
    pub preset: TipLoadPreset,
}

/// Direction of change with payload.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// The value grows with payload.
    Increasing,
    /// The value falls with payload.
    Decreasing,
    /// No change, or too few values to tell.
    Flat,
}

impl Direction {
    fn of(value: f64) -> Direction {
        if value > 0.0 {
            Direction::Increasing
        } else if value < 0.0 {
            Direction::Decreasing
        } else {
            Direction::Flat
        }
    }

    /// An arrow for tables.
    pub fn arrow(self) -> &'static str {
        match self {
            Direction::Increasing => "↑",
            Direction::Decreasing => "↓",
            Direction::Flat => "→",
        }
    }
}

/// The trend of one metric of one link, the run's beside the paper's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trend {
    /// Link, 0-based (numbered from 1 in JSON).
    #[serde(serialize_with = "crate::model::serialize_one_based")]
    pub link: usize,
    /// The metric's name ([`METRICS`]).
    pub metric: &'static str,
    /// Sign of the paper's least-squares slope with payload.
    pub paper: Direction,
    /// Sign of the run's.
    pub reproduced: Direction,
    /// Consecutive-payload changes in the paper's direction.
    pub steps_agreeing: usize,
    /// Consecutive-payload changes compared.
    pub steps_compared: usize,
}

/// One row of Table II: a link at a payload, reproduced and published.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Row {
    /// Link, 0-based (numbered from 1 in JSON).
    #[serde(serialize_with = "crate::model::serialize_one_based")]
    pub link: usize,
    /// `M_p`, kg.
    pub payload_kg: f64,
    /// The run's metrics.
    pub reproduced: StepSummary,
    /// The paper's.
    pub paper: PaperStepRow,
}

/// How well one variant reproduces Table II.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantScore {
    /// The variant.
    pub variant: Variant,
    /// Mean of the relative errors `|r − p| / |p|`.
    pub mean_relative_error: f64,
    /// Their median.
    pub median_relative_error: f64,
    /// Number of metrics compared.
    pub compared: usize,
    /// Number of the paper's metrics the run leaves undefined.
    pub missing: usize,
    /// The six trends, link 1 then link 2, in [`METRICS`] order.
    pub trends: Vec<Trend>,
    /// The rows of Table II the paper lists, link 1 then link 2, by payload.
    pub table2: Vec<Table2Row>,
}

impl VariantScore {
    /// Trends whose direction is the paper's.
    pub fn trends_reproduced(&self) -> usize {
        self.trends
            .iter()
            .filter(|t| t.reproduced == t.paper)
            .count()
    }

    /// Consecutive-payload changes in the paper's direction, and how many were compared.
    pub fn steps_reproduced(&self) -> (usize, usize) {
        self.trends.iter().fold((0, 0), |(agree, all), t| {
            (agree + t.steps_agreeing, all + t.steps_compared)
        })
    }
}

/// Every variant's score (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantStudy {
    /// Modes per link of every run.
    pub modes_per_link: usize,
    /// Payloads of the experiment, kg.
    pub payloads_kg: Vec<f64>,
    /// One score per variant: model, then damping, then preset, in the order of
    /// [`ModelKind::ALL`], [`DAMPING_VARIANTS`] and [`TipLoadPreset::ALL`].
    pub variants: Vec<VariantScore>,
    /// Index of the variant with the lowest mean relative error.
    pub best: usize,
}

impl VariantStudy {
    /// The best variant's score.
    pub fn best(&self) -> &VariantScore {
        &self.variants[self.best]
    }
}

/// Runs the paper's experiment for every variant and scores each against Table II.
///
/// # Errors
/// [`ReproduceError`] for an invalid experiment or spec, or a run that fails.
pub fn compare_variants(
    experiment: &Experiment,
    base_spec: &Spec,
    modes_per_link: Option<usize>,
) -> Result<VariantStudy, ReproduceError> {
    let mut variants = Vec::new();
    let mut modes_used = crate::model::generated::two_link_modes(base_spec)?;
    for model in ModelKind::ALL {
        for damping in DAMPING_VARIANTS {
            let spec = base_spec.with_damping(damping)?;
            let options = ReproductionOptions {
                presets: TipLoadPreset::ALL.to_vec(),
                modes_per_link,
                model,
                ..ReproductionOptions::default()
            };
            let reproduction = reproduce(experiment, &spec, &options)?;
            modes_used = reproduction.modes_per_link;
            for preset in &reproduction.presets {
                let variant = Variant {
                    model,
                    damping,
                    preset: preset.preset,
                };
                variants.push(score(variant, preset));
            }
        }
    }
    let best = (0..variants.len())
        .min_by(|&a, &b| {
            variants[a]
                .mean_relative_error
                .total_cmp(&variants[b].mean_relative_error)
        })
        .unwrap_or(0);
    Ok(VariantStudy {
        modes_per_link: modes_used,
        payloads_kg: experiment.payloads_kg.clone(),
        variants,
        best,
    })
}

/// Scores one sweep against the paper's Table II.
fn score(variant: Variant, sweep: &PresetReproduction) -> VariantScore {
    // 1. Table II rows the paper lists, link 1 then link 2.
    let mut table2 = Vec::new();
    for link in 0..crate::paper::LINKS {
        for run in &sweep.runs {
            let result = &run.links[link];
            if let Some(paper) = result.paper_steps {
                table2.push(Table2Row {
                    link,
                    payload_kg: run.payload_kg,
                    reproduced: result.steps,
                    paper,
                });
            }
        }
    }
    // 2. Relative errors of every metric.
    let mut errors = Vec::new();
    let mut missing = 0;
    for row in &table2 {
        for metric in &METRICS {
            let paper = (metric.paper)(&row.paper);
            match (metric.reproduced)(&row.reproduced) {
                Some(value) if paper != 0.0 => errors.push((value - paper).abs() / paper.abs()),
                Some(_) => {}
                None => missing += 1,
            }
        }
    }
    // 3. Trends and steps of each metric of each link.
    let mut trends = Vec::new();
    for link in 0..crate::paper::LINKS {
        let rows: Vec<&Table2Row> = table2.iter().filter(|r| r.link == link).collect();
        for metric in &METRICS {
            trends.push(trend(link, metric, &rows));
        }
    }
    errors.sort_by(f64::total_cmp);
    let mean_relative_error = if errors.is_empty() {
        f64::NAN
    } else {
        errors.iter().sum::<f64>() / errors.len() as f64
    };
    VariantScore {
        variant,
        mean_relative_error,
        median_relative_error: median(&errors),
        compared: errors.len(),
        missing,
        trends,
        table2,
    }
}

/// The trend of `metric` over one link's rows (ascending payload).
fn trend(link: usize, metric: &'static Metric, rows: &[&Table2Row]) -> Trend {
    let paper: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.payload_kg, (metric.paper)(&r.paper)))
        .collect();
    let reproduced: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| (metric.reproduced)(&r.reproduced).map(|v| (r.payload_kg, v)))
        .collect();
    let mut steps_agreeing = 0;
    let mut steps_compared = 0;
    for pair in rows.windows(2) {
        let paper_change = (metric.paper)(&pair[1].paper) - (metric.paper)(&pair[0].paper);
        if let (Some(a), Some(b)) = (
            (metric.reproduced)(&pair[0].reproduced),
            (metric.reproduced)(&pair[1].reproduced),
        ) {
            steps_compared += 1;
            if Direction::of(b - a) == Direction::of(paper_change) {
                steps_agreeing += 1;
            }
        }
    }
    Trend {
        link,
        metric: metric.name,
        paper: Direction::of(least_squares_slope(&paper)),
        reproduced: Direction::of(least_squares_slope(&reproduced)),
        steps_agreeing,
        steps_compared,
    }
}

/// Slope of the least-squares line through `(x, y)` points; 0 for fewer than two distinct x.
fn least_squares_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return 0.0;
    }
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    if sxx == 0.0 {
        0.0
    } else {
        sxy / sxx
    }
}

/// Median of sorted values (NaN when empty).
fn median(sorted: &[f64]) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// The damping law as a reader writes it.
pub fn damping_label(damping: DampingSpec) -> String {
    match damping {
        DampingSpec::SqrtStiffnessFactor(c) => format!("d = {c} √K"),
        DampingSpec::Ratio(ratio) => format!("ζ = {ratio}"),
        DampingSpec::KelvinVoigt(beta) => format!("D = {beta} s · K"),
    }
}

/// `variants.md`: the variant table, the trends of every variant beside the paper's, and the
/// best variant's Table II beside the paper's.
pub fn variants_markdown(study: &VariantStudy) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Which model did the paper simulate? Table II by variant\n\n\
         {} modes per link; relative error `|r − p| / |p|` over rise, settling and overshoot of \
         both links at every payload; trends: sign of the least-squares slope with payload \
         (6); steps: direction of each change between consecutive payloads. Best (lowest \
         mean error) in bold.\n",
        study.modes_per_link
    );
    let _ = writeln!(
        out,
        "| model | damping | tip loads | mean rel. error | median rel. error | compared (missing) | trends | steps |"
    );
    let _ = writeln!(out, "|---|---|---|---:|---:|---:|---:|---:|");
    for (index, score) in study.variants.iter().enumerate() {
        let (steps, compared_steps) = score.steps_reproduced();
        let bold = if index == study.best { "**" } else { "" };
        let _ = writeln!(
            out,
            "| {bold}{}{bold} | {bold}{}{bold} | {bold}{}{bold} | {bold}{:.3}{bold} | {bold}{:.3}{bold} | {} ({}) | {} of {} | {} of {} |",
            score.variant.model,
            damping_label(score.variant.damping),
            score.variant.preset,
            score.mean_relative_error,
            score.median_relative_error,
            score.compared,
            score.missing,
            score.trends_reproduced(),
            score.trends.len(),
            steps,
            compared_steps,
        );
    }

    let _ = writeln!(
        out,
        "\n## Direction of change with payload (↑ grows, ↓ falls)\n"
    );
    let Some(first) = study.variants.first() else {
        return out;
    };
    let headers: Vec<String> = first
        .trends
        .iter()
        .map(|t| format!("link {} {}", t.link + 1, t.metric))
        .collect();
    let _ = writeln!(out, "| variant | {} |", headers.join(" | "));
    let _ = writeln!(out, "|---|{}", "---|".repeat(headers.len()));
    let paper: Vec<&str> = first.trends.iter().map(|t| t.paper.arrow()).collect();
    let _ = writeln!(out, "| paper | {} |", paper.join(" | "));
    for score in &study.variants {
        let arrows: Vec<&str> = score.trends.iter().map(|t| t.reproduced.arrow()).collect();
        let _ = writeln!(
            out,
            "| {}, {}, {} | {} |",
            score.variant.model,
            damping_label(score.variant.damping),
            score.variant.preset,
            arrows.join(" | ")
        );
    }

    let best = study.best();
    let _ = writeln!(
        out,
        "\n## Table II of the best variant ({}, {}, {}) beside the paper's\n",
        best.variant.model,
        damping_label(best.variant.damping),
        best.variant.preset
    );
    let _ = writeln!(
        out,
        "| link | payload (g) | θ_i(end) (rad) | rise paper / repr. (s) | settling paper / repr. (s) | overshoot paper / repr. (%) |"
    );
    let _ = writeln!(out, "|---|---:|---:|---|---|---|");
    for row in &best.table2 {
        let _ = writeln!(
            out,
            "| {} | {} | {:.4} | {:.3} / {} | {:.3} / {} | {:.2} / {} |",
            row.link + 1,
            grams(row.payload_kg),
            row.reproduced.final_angle_rad,
            row.paper.rise_time_s,
            fixed(row.reproduced.rise_time_s, 3),
            row.paper.settling_time_s,
            fixed(row.reproduced.settling_time_s, 3),
            row.paper.overshoot_percent,
            fixed(row.reproduced.overshoot_percent, 2),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_squares_slope_of_a_line_is_its_slope() {
        let points = [(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)];
        assert!((least_squares_slope(&points) - 2.0).abs() < 1e-15);
        assert_eq!(least_squares_slope(&[(1.0, 2.0)]), 0.0);
    }

    #[test]
    fn a_wiggle_does_not_reverse_a_trend() {
        // The paper's link-2 settling times: not monotone, but falling overall.
        let settling = [1.803, 1.802, 1.799, 1.800, 1.796, 1.798];
        let points: Vec<(f64, f64)> = settling
            .iter()
            .enumerate()
            .map(|(i, &y)| (0.02 * i as f64, y))
            .collect();
        assert_eq!(
            Direction::of(least_squares_slope(&points)),
            Direction::Decreasing
        );
    }

    #[test]
    fn median_of_even_and_odd_counts() {
        assert_eq!(median(&[1.0, 2.0, 4.0]), 2.0);
        assert_eq!(median(&[1.0, 2.0, 4.0, 8.0]), 3.0);
        assert!(median(&[]).is_nan());
    }
}
