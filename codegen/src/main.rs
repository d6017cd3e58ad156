//! `codegen`: derives the closed-form model of MODEL.md with Symbolica and writes the
//! `generated` crate (`generated/src/lib.rs` and one `modesN.rs` per mode count).
//!
//! Usage: `cargo codegen [--check] [--modes LIST] [--kinematics LIST] [--without PARTS]
//! [--out DIR]`. With
//! `--check` nothing is written: the output is compared with the files on disk, a diff is
//! printed and the exit code is 1 when they differ. Everything runs on one thread
//! (Symbolica's restricted mode).
//!
//! The committed crate's module set is [`COMMITTED_MODES`] with the paper's kinematics and
//! [`COMMITTED_FORESHORTENED_MODES`] with the foreshortened ones. Into `generated/src` (the default
//! `--out`) a run writes `lib.rs` declaring exactly that set, whatever subset `--modes`
//! derives, so a subset run never leaves the workspace broken; a module outside the set (a
//! mode count not committed, or a reduced structure from `--without`) is refused there and
//! needs an explicit `--out DIR`, where `lib.rs` declares the modules derived in that run.
//!
//! Each module is derived in a child process of its own (`codegen --module N --to FILE`, with
//! `--kinematics foreshortened` for a foreshortened one), one
//! after the other. Derived in one process, `modes2.rs` came out different depending on
//! whether `modes1` had been derived before it (measured: another optimised instruction
//! order); a fresh process per module makes `modesN.rs` depend on `N` (and `--without`) alone.

mod derive;
mod emit;
mod render;
mod symbols;

use clap::builder::PossibleValuesParser;
use clap::error::ErrorKind;
use clap::{CommandFactory, Parser};
use render::LibraryModule;
use symbols::{Kinematics, Structure};

use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Modes per link of the modules of the committed `generated` crate (every body present):
/// the one list of them. `generated/src/lib.rs` declares these modules and emits them as
/// `generated::MODULES` and the dispatch macro `generated::with_module!`.
const COMMITTED_MODES: [usize; 3] = [1, 2, 3];

/// Modes per link of the committed modules with the foreshortened kinematics
/// (`modesN_foreshortened`): `generated::FORESHORTENED_MODULES` and
/// `generated::with_foreshortened_module!`. Not 3: `modes2_foreshortened` already took 422 s
/// and 1.69 MB (against 24 s and 227 kB for `modes2`), and the third mode multiplies both
/// again (see benches/README.md, "Foreshortened modules").
const COMMITTED_FORESHORTENED_MODES: [usize; 2] = [1, 2];

/// Mode counts per link that `--modes` accepts.
const DERIVABLE_MODES: RangeInclusive<usize> = 1..=4;

/// Derives the closed-form model symbolically and writes (or checks) the `generated` crate.
#[derive(Debug, Parser)]
#[command(name = "codegen")]
struct Cli {
    /// Compare the output with the files on disk instead of writing it: print a diff and exit
    /// with code 1 when they differ.
    #[arg(long)]
    check: bool,
    /// Modes per link of the modules to derive, comma-separated [default: the committed
    /// modules].
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        value_parser = parse_mode_count
    )]
    modes: Vec<usize>,
    /// Kinematics of the modules to derive, comma-separated: `paper`, `foreshortened`
    /// [default: both, each for the mode counts committed with it unless `--modes` is given].
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = kinematics_names())]
    kinematics: Vec<String>,
    /// Optional bodies to leave out (exactly zero in the derivation), comma-separated. The
    /// result is a reduced module, which needs `--out`.
    #[arg(long, value_name = "PARTS", value_delimiter = ',', value_parser = part_names())]
    without: Vec<String>,
    /// Directory to write to [default: the committed `generated/src`].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print how long each module takes.
    #[arg(long)]
    timings: bool,
    /// Child mode: derive the module with this many modes per link in this process.
    #[arg(long, value_name = "N", value_parser = parse_mode_count, hide = true, requires = "to")]
    module: Option<usize>,
    /// Child mode: the file the module is written to.
    #[arg(long, value_name = "FILE", hide = true, requires = "module")]
    to: Option<PathBuf>,
}

fn parse_mode_count(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if DERIVABLE_MODES.contains(&n) => Ok(n),
        _ => Err(format!(
            "`{text}` is not a mode count in {}..={}",
            DERIVABLE_MODES.start(),
            DERIVABLE_MODES.end()
        )),
    }
}

fn kinematics_names() -> PossibleValuesParser {
    PossibleValuesParser::new(Kinematics::ALL.map(Kinematics::name))
}

fn kinematics_of(name: &str) -> Kinematics {
    Kinematics::ALL
        .into_iter()
        .find(|k| k.name() == name)
        .expect("clap accepts only the names of Kinematics::ALL")
}

fn part_names() -> PossibleValuesParser {
    PossibleValuesParser::new(Structure::PARTS.map(|(name, _)| name))
}

/// What a run derives and where it writes.
struct Plan {
    /// The directory of `lib.rs` and the modules.
    out: PathBuf,
    /// The modules `lib.rs` declares.
    library: Vec<LibraryModule>,
    /// The modules this run derives.
    derived: Vec<LibraryModule>,
    structure: Structure,
}

impl Plan {
    /// The plan of `cli`, or why it would break the committed crate.
    fn new(cli: &Cli, structure: Structure) -> Result<Plan, String> {
        let mut modes = cli.modes.clone();
        modes.sort_unstable();
        modes.dedup();
        let kinematics: Vec<Kinematics> = if cli.kinematics.is_empty() {
            Kinematics::ALL.to_vec()
        } else {
            Kinematics::ALL
                .into_iter()
                .filter(|k| cli.kinematics.iter().any(|name| kinematics_of(name) == *k))
                .collect()
        };
        // Without `--modes`, each kinematics derives the mode counts committed with it.
        let modes_given = !modes.is_empty();
        let derived: Vec<LibraryModule> = kinematics
            .iter()
            .flat_map(|&kinematics| {
                let counts: Vec<usize> = if modes_given {
                    modes.clone()
                } else {
                    committed_modes(kinematics).to_vec()
                };
                counts.into_iter().map(move |n| LibraryModule {
                    name: structure.module_name(n, kinematics),
                    modes_per_link: n,
                    kinematics,
                })
            })
            .collect();
        let committed = committed_modules();
        let out = cli.out.clone().unwrap_or_else(committed_dir);
        let library = if writes_committed_crate(&out) {
            let foreign: Vec<String> = derived
                .iter()
                .filter(|d| !committed.contains(d))
                .map(|d| format!("`{}`", d.name))
                .collect();
            if !foreign.is_empty() {
                let names: Vec<&str> = committed.iter().map(|m| m.name.as_str()).collect();
                return Err(format!(
                    "{} is not a module of the committed `generated` crate ({}): written into {} \
                     it would be a file that lib.rs does not declare; pass --out DIR to write it \
                     elsewhere",
                    foreign.join(", "),
                    names.join(", "),
                    out.display()
                ));
            }
            committed
        } else {
            derived.clone()
        };
        Ok(Plan {
            out,
            library,
            derived,
            structure,
        })
    }

    /// `lib.rs` and each derived module, as (file name, text).
    fn render(&self, timings: bool) -> Result<Vec<(String, String)>, String> {
        let mut files = vec![("lib.rs".to_string(), render::library(&self.library))];
        for module in &self.derived {
            let start = Instant::now();
            let n = module.modes_per_link;
            let text = derive_in_child(n, &self.structure, module.kinematics)
                .map_err(|message| format!("{}: {message}", module.name))?;
            if timings {
                eprintln!(
                    "{} (modes_per_link = {n}): derived and emitted in {:.2} s, {} bytes",
                    module.name,
                    start.elapsed().as_secs_f64(),
                    text.len()
                );
            }
            files.push((format!("{}.rs", module.name), text));
        }
        Ok(files)
    }
}

/// The committed `generated/src`.
fn committed_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../generated/src")
}

/// The mode counts committed with `kinematics`.
fn committed_modes(kinematics: Kinematics) -> &'static [usize] {
    match kinematics {
        Kinematics::Paper => &COMMITTED_MODES,
        Kinematics::Foreshortened => &COMMITTED_FORESHORTENED_MODES,
    }
}

/// The modules of the committed crate, from [`COMMITTED_MODES`] and
/// [`COMMITTED_FORESHORTENED_MODES`]: the paper's first, in the order `lib.rs` declares them.
fn committed_modules() -> Vec<LibraryModule> {
    Kinematics::ALL
        .into_iter()
        .flat_map(|kinematics| {
            committed_modes(kinematics)
                .iter()
                .map(move |&n| LibraryModule {
                    name: Structure::FULL.module_name(n, kinematics),
                    modes_per_link: n,
                    kinematics,
                })
        })
        .collect()
}

/// Whether `out` is the committed `generated/src` (however it is spelled).
fn writes_committed_crate(out: &Path) -> bool {
    match (committed_dir().canonicalize(), out.canonicalize()) {
        (Ok(committed), Ok(out)) => committed == out,
        _ => false,
    }
}

/// Stops with clap's usage error (`error: …`, exit code 2).
fn usage_error(kind: ErrorKind, message: String) -> ! {
    Cli::command().error(kind, message).exit()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let structure = cli
        .without
        .iter()
        .try_fold(Structure::FULL, |structure, part| structure.without(part))
        .unwrap_or_else(|message| usage_error(ErrorKind::InvalidValue, message));
    if let (Some(n), Some(to)) = (cli.module, &cli.to) {
        let kinematics = match cli.kinematics.as_slice() {
            [] => Kinematics::Paper,
            [name] => kinematics_of(name),
            _ => usage_error(
                ErrorKind::ArgumentConflict,
                "--module derives one module: give at most one --kinematics".to_string(),
            ),
        };
        return derive_here(n, structure, kinematics, to);
    }
    let plan = Plan::new(&cli, structure)
        .unwrap_or_else(|message| usage_error(ErrorKind::ArgumentConflict, message));
    let files = match plan.render(cli.timings) {
        Ok(files) => files,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
    };
    if cli.check {
        check(&plan.out, &files)
    } else {
        write(&plan.out, &files)
    }
}

/// Child mode: derives one module in this process and writes it to `to`.
fn derive_here(n: usize, structure: Structure, kinematics: Kinematics, to: &Path) -> ExitCode {
    match std::fs::write(to, render::module(n, structure, kinematics)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot write {}: {e}", to.display());
            ExitCode::from(2)
        }
    }
}

/// Writes `files` into `out`.
fn write(out: &Path, files: &[(String, String)]) -> ExitCode {
    for (name, text) in files {
        let path = out.join(name);
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(2);
        }
        eprintln!("wrote {}", path.display());
    }
    ExitCode::SUCCESS
}

/// Compares `files` with those in `out`: exit code 1 and a diff of each stale file.
fn check(out: &Path, files: &[(String, String)]) -> ExitCode {
    let mut stale = false;
    for (name, text) in files {
        let path = out.join(name);
        let current = std::fs::read_to_string(&path).unwrap_or_default();
        if &current != text {
            stale = true;
            eprintln!(
                "stale: {} differs from the generator's output",
                path.display()
            );
            print_diff(&current, text);
        }
    }
    if stale {
        eprintln!("generated code is stale: run `cargo codegen` and commit the result");
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Runs `codegen --module n` in a fresh process and returns the module's text.
fn derive_in_child(
    n: usize,
    structure: &Structure,
    kinematics: Kinematics,
) -> Result<String, String> {
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot locate the codegen binary: {e}"))?;
    let to = std::env::temp_dir().join(format!(
        "flexarm-codegen-{}-{}.rs",
        std::process::id(),
        structure.module_name(n, kinematics)
    ));
    let mut command = std::process::Command::new(exe);
    if !structure.absent().is_empty() {
        command.args(["--without", &structure.absent().join(",")]);
    }
    if kinematics != Kinematics::Paper {
        command.args(["--kinematics", kinematics.name()]);
    }
    let output = command
        .args(["--module", &n.to_string(), "--to"])
        .arg(&to)
        .output()
        .map_err(|e| format!("cannot start the generator: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "the generator failed: {}",
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    let text =
        std::fs::read_to_string(&to).map_err(|e| format!("cannot read {}: {e}", to.display()));
    std::fs::remove_file(&to).ok();
    text
}

/// A short line diff: the first differing lines of the committed and the fresh text.
fn print_diff(old: &str, new: &str) {
    let old: Vec<&str> = old.lines().collect();
    let new: Vec<&str> = new.lines().collect();
    let mut shown = 0;
    for i in 0..old.len().max(new.len()) {
        let (a, b) = (old.get(i), new.get(i));
        if a != b {
            if let Some(a) = a {
                eprintln!("{:>6} - {a}", i + 1);
            }
            if let Some(b) = b {
                eprintln!("{:>6} + {b}", i + 1);
            }
            shown += 1;
            if shown >= 20 {
                eprintln!("       … (more differences)");
                break;
            }
        }
    }
}
