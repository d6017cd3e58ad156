//! `flexarm reproduce`: the paper's experiment (Section IV) for every tip-load preset, and
//! its outputs in one directory: `table2.md/.csv`, `table3.md/.csv`, `fig2`–`fig5` and
//! `arm_snapshots` (`.svg`, `.png`; the first preset's, the others' with a `_<preset>`
//! suffix) and `results.json`; a summary on the terminal. With `--docs`, exactly the figures
//! the documentation embeds, into `docs/figures/` (`validate::paper::plots::DOCS_FIGURES`),
//! and nothing else. With `--model linearised`, every run integrates the LTI model about rest
//! instead of the full equations. With `--variants`, the study of which model the paper
//! simulated (`validate::studies::variants`): `variants.md` and `variants.json`.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use model_spec::TipLoadPreset;

use super::{
    generated_modes_help, load_experiment, load_spec, written_summary, CliResult, IntegratorArgs,
};
use validate::model::lti::ModelKind;
use validate::paper::files::{write_reproduction_files, write_text_files};
use validate::paper::report::terminal_summary;
use validate::paper::{reproduce, ReproductionOptions};
use validate::studies::docs_figures::write_docs_figures;
use validate::studies::variants::{compare_variants, variants_markdown};

/// Options of `flexarm reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output directory (created if missing) [default: out, with --docs: docs/figures].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Spec file every run starts from (TOML) [default: model_spec/specs/paper.toml if it
    /// exists, else the embedded Table I spec]; payload and tip loads are set per run.
    #[arg(long, value_name = "FILE")]
    pub spec: Option<PathBuf>,
    /// Experiment file (TOML; must be a bang-bang torque) [default:
    /// model_spec/experiments/paper_payload_sweep.toml if it exists, else the embedded one].
    #[arg(long, value_name = "FILE")]
    pub experiment: Option<PathBuf>,
    /// Number of modes per link, replacing the spec's (see [`generated_modes_help`]).
    #[arg(long, value_name = "N", help = generated_modes_help())]
    pub modes: Option<usize>,
    /// Skip the figures (tables and results.json only).
    #[arg(long)]
    pub no_figures: bool,
    /// Write exactly the figures the documentation embeds (SVG and PNG) into --out
    /// [default: docs/figures], and no tables or JSON; run from the repository root.
    #[arg(long, conflicts_with = "no_figures")]
    pub docs: bool,
    /// The equations of motion every run integrates: the full ones, or the LTI model about
    /// rest (`M(0)`, no bias, the same `K`, `D`, `B`).
    #[arg(long, value_enum, default_value_t = ModelKind::Full)]
    pub model: ModelKind,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
    /// Compare the variants {full, linearised} × {d = 0.1 √K, ζ = 0.05} × the tip-load
    /// presets against the paper's Table II; writes variants.md and variants.json into --out.
    #[arg(long, conflicts_with_all = ["docs", "no_figures", "model"])]
    pub variants: bool,
}

/// `--out` without `--docs`.
const DEFAULT_OUT: &str = "out";
/// `--out` with `--docs`, relative to the repository root.
const DOCS_OUT: &str = "docs/figures";

/// Runs `flexarm reproduce`.
pub fn run(args: &ReproduceArgs) -> CliResult {
    let start = Instant::now();
    let spec = load_spec(args.spec.as_deref())?;
    let mut experiment = load_experiment(args.experiment.as_deref())?;
    args.integrator.apply(&mut experiment)?;
    if args.variants {
        return run_variants(args, &spec, &experiment, start);
    }
    let options = ReproductionOptions {
        presets: TipLoadPreset::ALL.to_vec(),
        modes_per_link: args.modes,
        model: args.model,
        ..ReproductionOptions::default()
    };
    let reproduction = reproduce(&experiment, &spec, &options)?;
    let compute_time_s = start.elapsed().as_secs_f64();
    let default_out = if args.docs { DOCS_OUT } else { DEFAULT_OUT };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(default_out));
    if args.docs {
        let written = write_docs_figures(&reproduction, &out)?;
        println!("{}", written_summary(&out, &written));
        return Ok(());
    }

    let written =
        write_reproduction_files(&reproduction, &out, !args.no_figures, start, compute_time_s)?;
    print!("{}", terminal_summary(&reproduction));
    println!("\n{}", written_summary(&out, &written));
    println!(
        "{} runs ({} model, {} presets × {} payloads, {} modes per link, h = {} s, {} s); \
         simulation and analysis {:.3} s, total {:.3} s",
        reproduction.presets.len() * experiment.payloads_kg.len(),
        reproduction.model,
        reproduction.presets.len(),
        experiment.payloads_kg.len(),
        reproduction.modes_per_link,
        experiment.step,
        experiment.duration,
        compute_time_s,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `--variants`: every variant's Table II score, printed and written as variants.md and
/// variants.json.
fn run_variants(
    args: &ReproduceArgs,
    spec: &model_spec::Spec,
    experiment: &model_spec::Experiment,
    start: Instant,
) -> CliResult {
    let study = compare_variants(experiment, spec, args.modes)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_OUT));
    let markdown = variants_markdown(&study);
    let json = serde_json::to_string_pretty(&study)?;
    let written = write_text_files(
        &out,
        &[("variants.md", &markdown), ("variants.json", &json)],
    )?;
    print!("{markdown}");
    println!("\n{}", written_summary(&out, &written));
    println!(
        "{} variants × {} payloads, {} modes per link; {:.3} s",
        study.variants.len(),
        study.payloads_kg.len(),
        study.modes_per_link,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
