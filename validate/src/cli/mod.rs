//! The subcommands of `flexarm`, one module each, and what they share: the result type, how
//! `--spec` and `--experiment` find their files, the model options, the coordinate names,
//! how state and torque vectors are parsed and how written files are reported. Subcommands
//! share code only through this module, never by importing each other.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use model_spec::{Experiment, Spec, SpecError, TipLoadPreset, MAX_MODES_PER_LINK};
use validate::figures::{write_svg_and_png, Picture};
use validate::model::generated::supported_modes_text;

pub mod convergence;
pub mod equilibrium;
pub mod eval;
pub mod exact;
pub mod fmu;
pub mod linearise;
pub mod modal;
pub mod modes;
pub mod reproduce;
pub mod robustness;
pub mod shape;
pub mod simulate;

/// Exit code of a command that fails (bad input, unreadable file, failed computation).
pub const ERROR_EXIT_CODE: u8 = 2;

/// What a subcommand returns; `main` prints the error as `error: <message>`.
pub type CliResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;

/// Whether `error` is a write to a closed pipe (stdout piped into `head`, say).
pub fn is_broken_pipe(error: &(dyn std::error::Error + 'static)) -> bool {
    error
        .downcast_ref::<std::io::Error>()
        .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
}

/// `--plot DIR`: writes `pictures` into `directory` (SVG and PNG) and reports the files on
/// `out` after a blank line, or on standard error under `--json`, so that standard output
/// stays pure JSON.
pub fn write_plot<P: Picture>(
    out: &mut impl Write,
    pictures: &[(String, P)],
    directory: &Path,
    json: bool,
) -> CliResult {
    let written = write_svg_and_png(pictures, directory)?;
    let summary = written_summary(directory, &written);
    if json {
        eprintln!("{summary}");
    } else {
        writeln!(out, "\n{summary}")?;
    }
    Ok(())
}

/// `wrote N files to DIR: a.svg, a.png, …` for `files` written into `directory`.
pub fn written_summary(directory: &Path, files: &[PathBuf]) -> String {
    let names: Vec<String> = files
        .iter()
        .filter_map(|path| {
            path.file_name()
                .map(|name| name.to_string_lossy().into_owned())
        })
        .collect();
    format!(
        "wrote {} files to {}: {}",
        files.len(),
        directory.display(),
        names.join(", ")
    )
}

/// Where `--spec` looks when it is not given, relative to the current directory.
pub const DEFAULT_SPEC_PATH: &str = "model_spec/specs/paper.toml";

/// The spec named by `--spec`, or, without it, `model_spec/specs/paper.toml` under the
/// current directory if that file exists, else the embedded [`Spec::paper`]. A given path
/// that cannot be read or is invalid is an error naming the path.
pub fn load_spec(path: Option<&Path>) -> Result<Spec, SpecError> {
    load_or_default(path, DEFAULT_SPEC_PATH, Spec::from_path, Spec::paper)
}

/// Where `--experiment` looks when it is not given, relative to the current directory.
pub const DEFAULT_EXPERIMENT_PATH: &str = "model_spec/experiments/paper_payload_sweep.toml";

/// The experiment named by `--experiment`, or, without it,
/// `model_spec/experiments/paper_payload_sweep.toml` under the current directory if that
/// file exists, else the embedded [`Experiment::paper`].
pub fn load_experiment(path: Option<&Path>) -> Result<Experiment, SpecError> {
    load_or_default(
        path,
        DEFAULT_EXPERIMENT_PATH,
        Experiment::from_path,
        Experiment::paper,
    )
}

/// `read(path)` if a path is given; else `read(default)` if that file exists under the
/// current directory; else the `embedded` value.
fn load_or_default<T>(
    path: Option<&Path>,
    default: &str,
    read: impl Fn(&Path) -> Result<T, SpecError>,
    embedded: impl FnOnce() -> T,
) -> Result<T, SpecError> {
    match path {
        Some(path) => read(path),
        None if Path::new(default).is_file() => read(Path::new(default)),
        None => Ok(embedded()),
    }
}

/// The options that pick the arm: spec file and payload.
#[derive(Debug, Args)]
pub struct ArmArgs {
    /// Spec file (TOML) [default: model_spec/specs/paper.toml if it exists, else the embedded
    /// Table I spec].
    #[arg(long, value_name = "FILE")]
    pub spec: Option<PathBuf>,
    /// Payload mass M_p in kg, replacing the spec's.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub payload_kg: Option<f64>,
}

impl ArmArgs {
    /// The spec with the payload override applied, validated.
    pub fn spec(&self) -> Result<Spec, SpecError> {
        let spec = load_spec(self.spec.as_deref())?;
        match self.payload_kg {
            Some(kg) => spec.with_payload_mass(kg),
            None => Ok(spec),
        }
    }
}

/// The options that pick the model: spec file, payload, modes per link, tip-load preset.
#[derive(Debug, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Number of modes per link, replacing the spec's (see [`model_modes_help`]).
    #[arg(long, value_name = "N", help = model_modes_help())]
    pub modes: Option<usize>,
    /// Tip-load preset of the mode shapes (`physical`, `as_printed` or `hinged`), replacing
    /// the spec's.
    #[arg(long, value_name = "PRESET", value_parser = parse_preset)]
    pub tip_loads: Option<TipLoadPreset>,
    /// Kinematics with foreshortening (true) or the paper's (false), replacing the spec's
    /// `foreshortening`; the foreshortened closed form exists for 1 or 2 modes per link.
    #[arg(long, value_name = "BOOL", action = clap::ArgAction::Set)]
    pub foreshortening: Option<bool>,
}

/// The help of `--modes` in [`ModelArgs`]: the mode counts of the mode shapes
/// (`model_spec::MAX_MODES_PER_LINK`) and of the generated modules (`generated::MODULES`).
pub fn model_modes_help() -> String {
    format!(
        "Number of modes per link, replacing the spec's (1 to {MAX_MODES_PER_LINK} for `modes`; \
         the generated closed form exists for {})",
        supported_modes_text()
    )
}

/// The help of a `--modes` that needs the generated closed form (`generated::MODULES`).
pub fn generated_modes_help() -> String {
    format!(
        "Number of modes per link, replacing the spec's ({})",
        supported_modes_text()
    )
}

fn parse_preset(name: &str) -> Result<TipLoadPreset, String> {
    TipLoadPreset::from_name(name).map_err(|error| error.to_string())
}

impl ModelArgs {
    /// The spec with the overrides applied (payload, modes, tip loads), validated.
    pub fn spec(&self) -> Result<Spec, SpecError> {
        let mut spec = self.arm.spec()?;
        if let Some(n) = self.modes {
            spec = spec.with_modes_per_link(n)?;
        }
        if let Some(preset) = self.tip_loads {
            spec = spec.with_tip_loads(preset);
        }
        if let Some(foreshortening) = self.foreshortening {
            spec = spec.with_foreshortening(foreshortening);
        }
        Ok(spec)
    }
}

/// Why the state vectors were rejected.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StateError {
    /// Wrong number of values.
    #[error(
        "--{option}: expected {expected} comma-separated values ({names}) for {modes} mode(s) \
         per link, got {found}"
    )]
    Count {
        /// `q` or `qdot`.
        option: &'static str,
        /// `2 + 2 n`.
        expected: usize,
        /// The coordinate names.
        names: String,
        /// Modes per link.
        modes: usize,
        /// Number of values given.
        found: usize,
    },
    /// Wrong number of values for a list of fixed names.
    #[error("--{option}: expected {expected} comma-separated values ({names}), got {found}")]
    CountOf {
        /// The option without dashes.
        option: &'static str,
        /// The number of names.
        expected: usize,
        /// The names.
        names: String,
        /// Number of values given.
        found: usize,
    },
    /// A value is not a number.
    #[error("--{option}: value {index} `{text}` is not a number")]
    NotANumber {
        /// `q` or `qdot`.
        option: &'static str,
        /// 1-based position.
        index: usize,
        /// The text.
        text: String,
    },
    /// A value is NaN or infinite.
    #[error("--{option}: value {index} is not finite ({value})")]
    NotFinite {
        /// `q` or `qdot`.
        option: &'static str,
        /// 1-based position.
        index: usize,
        /// The value.
        value: f64,
    },
}

pub use validate::model::coordinate_names;

/// A number as a person reads it in a sentence: as written (`0.5`, `-1.2`) unless it is huge
/// or tiny, then in scientific notation (`1e308`, not a 309-digit integer).
pub fn readable_number(value: f64) -> String {
    if value != 0.0 && !(1e-6..1e15).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// A matrix or vector entry for a column of `width` characters with `precision` digits in
/// scientific notation; a negative zero prints as `0`, since its sign carries no meaning here.
pub fn matrix_entry(value: f64, width: usize, precision: usize) -> String {
    format!("{:>width$.precision$e}", value + 0.0)
}

/// `--theta2`: a finite joint angle in rad.
pub fn parse_angle(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(angle) if angle.is_finite() => Ok(angle),
        Ok(angle) => Err(format!("must be a finite angle in rad, got {angle}")),
        Err(_) => Err(format!("must be an angle in rad, got {text:?}")),
    }
}
/// Parses `text` as exactly `2 + 2 · modes` finite comma-separated numbers.
pub fn parse_state(option: &'static str, text: &str, modes: usize) -> Result<Vec<f64>, StateError> {
    parse_chain_state(option, text, 2, modes)
}

/// Parses `text` as the `links (1 + modes)` finite comma-separated coordinates (or rates) of a
/// chain of `links` links.
pub fn parse_chain_state(
    option: &'static str,
    text: &str,
    links: usize,
    modes: usize,
) -> Result<Vec<f64>, StateError> {
    let names = validate::model::chain_coordinate_names(links, modes);
    let fields = split_list(text);
    if fields.len() != names.len() {
        let listed = if option == "qdot" {
            names
                .iter()
                .map(|n| format!("d{n}"))
                .collect::<Vec<_>>()
                .join(", ")
        } else {
            names.join(", ")
        };
        return Err(StateError::Count {
            option,
            expected: names.len(),
            names: listed,
            modes,
            found: fields.len(),
        });
    }
    parse_fields(option, &fields)
}

/// The comma-separated fields of `text` (none for blank text).
fn split_list(text: &str) -> Vec<&str> {
    if text.trim().is_empty() {
        Vec::new()
    } else {
        text.split(',').map(str::trim).collect()
    }
}

/// Parses `text` as exactly `names.len()` finite comma-separated numbers (`names` for the
/// message).
pub fn parse_values(
    option: &'static str,
    text: &str,
    names: &[&str],
) -> Result<Vec<f64>, StateError> {
    let fields = split_list(text);
    if fields.len() != names.len() {
        return Err(StateError::CountOf {
            option,
            expected: names.len(),
            names: names.join(", "),
            found: fields.len(),
        });
    }
    parse_fields(option, &fields)
}

/// Each field as a finite number, errors naming its 1-based position.
fn parse_fields(option: &'static str, fields: &[&str]) -> Result<Vec<f64>, StateError> {
    fields
        .iter()
        .enumerate()
        .map(|(index, field)| {
            let value: f64 = field.parse().map_err(|_| StateError::NotANumber {
                option,
                index: index + 1,
                text: (*field).to_string(),
            })?;
            if value.is_finite() {
                Ok(value)
            } else {
                Err(StateError::NotFinite {
                    option,
                    index: index + 1,
                    value,
                })
            }
        })
        .collect()
}

/// `--integrator`, `--rtol`, `--atol`: the time integrator of the runs, replacing the
/// experiment's (`integrator`, `rtol`, `atol`).
#[derive(Debug, Args)]
pub struct IntegratorArgs {
    /// Time integrator [default: the experiment's, else rk4]: rk4 (fixed step, --step),
    /// dopri5, dop853 (explicit, adaptive), sdirk4, rodas4 or rodas5p (implicit, adaptive,
    /// for stiff bases).
    /// The adaptive ones keep --step as the sampling step of the record.
    #[arg(long, value_name = "NAME", value_parser = parse_integrator)]
    pub integrator: Option<model_spec::Integrator>,
    /// Relative tolerance of the adaptive integrators, 0 < RTOL < 1 [default: the
    /// experiment's, else 1e-3].
    #[arg(long, value_name = "RTOL", allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive integrators, > 0 [default: the experiment's, else
    /// 1e-6].
    #[arg(long, value_name = "ATOL", allow_negative_numbers = true)]
    pub atol: Option<f64>,
}

impl IntegratorArgs {
    /// `experiment` with the integrator and tolerances given on the command line, checked as
    /// the experiment file's are (the error names `--rtol` or `--atol`).
    pub fn apply(&self, experiment: &mut Experiment) -> Result<(), String> {
        if let Some(integrator) = self.integrator {
            experiment.integrator = integrator;
        }
        for (option, given, field) in [
            ("--rtol", self.rtol, &mut experiment.rtol),
            ("--atol", self.atol, &mut experiment.atol),
        ] {
            if let Some(value) = given {
                let valid = match option {
                    "--rtol" => value > 0.0 && value < 1.0,
                    _ => value > 0.0 && value.is_finite(),
                };
                if !valid {
                    let rule = if option == "--rtol" {
                        "0 < rtol < 1"
                    } else {
                        "a positive finite number"
                    };
                    return Err(format!("{option} {value}: must be {rule}"));
                }
                *field = Some(value);
            }
        }
        Ok(())
    }
}

/// An integrator's name (`rk4`, `dopri5`, `dop853`, `sdirk4`, `rodas4`, `rodas5p`).
fn parse_integrator(name: &str) -> Result<model_spec::Integrator, String> {
    model_spec::Integrator::parse(name).ok_or_else(|| {
        let names: Vec<&str> = model_spec::Integrator::ALL
            .iter()
            .map(|i| i.name())
            .collect();
        format!("unknown integrator {name:?}; one of {}", names.join(", "))
    })
}
