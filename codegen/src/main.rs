//! `codegen`: derives the closed-form model of MODEL.md with Symbolica and writes the
//! `generated` crate (`generated/src/lib.rs` and one `modesN.rs` per mode count).
//!
//! Usage: `cargo codegen [--check] [--modes 1,2,3] [--out DIR]`. With `--check` nothing is
//! written: the output is compared with the files on disk, a diff is printed and the exit
//! code is 1 when they differ. Everything runs on one thread (Symbolica's restricted mode).
//!
//! Each module is derived in a child process of its own (`codegen --module N --to FILE`), one
//! after the other. Derived in one process, `modes2.rs` came out different depending on
//! whether `modes1` had been derived before it (measured: another optimised instruction
//! order); a fresh process per module makes `modesN.rs` depend on `N` (and `--without`) alone.

mod derive;
mod emit;
mod render;
mod symbols;

use symbols::Structure;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

struct Options {
    /// Hidden child mode: derive one module and write it to a file.
    module: Option<(usize, PathBuf)>,
    check: bool,
    /// Optional bodies left out of the derivation (`--without`).
    structure: Structure,
    modes: Vec<usize>,
    out: PathBuf,
    timings: bool,
}

fn parse_args() -> Result<Options, String> {
    let mut options = Options {
        module: None,
        check: false,
        structure: Structure::FULL,
        modes: vec![1, 2, 3],
        out: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../generated/src"),
        timings: false,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--check" => options.check = true,
            "--timings" => options.timings = true,
            "--modes" => {
                let list = args.next().ok_or("--modes needs a list such as 1,2,3")?;
                options.modes = list
                    .split(',')
                    .map(|m| match m.trim().parse::<usize>() {
                        Ok(n) if (1..=4).contains(&n) => Ok(n),
                        _ => Err(format!("--modes: `{m}` is not a mode count in 1..=4")),
                    })
                    .collect::<Result<_, _>>()?;
            }
            "--module" => {
                let n = args
                    .next()
                    .and_then(|m| m.parse::<usize>().ok())
                    .ok_or("--module needs a mode count")?;
                let to = args
                    .next()
                    .filter(|a| a == "--to")
                    .and(args.next())
                    .ok_or("--module N needs --to FILE")?;
                options.module = Some((n, PathBuf::from(to)));
            }
            "--without" => {
                let list = args
                    .next()
                    .ok_or("--without needs a list such as payload_inertia")?;
                for part in list.split(',') {
                    options.structure = options.structure.without(part.trim())?;
                }
            }
            "--out" => options.out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            "-h" | "--help" => {
                println!(
                    "usage: codegen [--check] [--modes 1,2,3] [--without PARTS] [--out DIR] [--timings]\n\
                     PARTS: comma-separated hub_inertias, motor2_mass, payload_mass, payload_inertia"
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument `{other}` (try --help)")),
        }
    }
    Ok(options)
}

fn main() -> ExitCode {
    let options = match parse_args() {
        Ok(o) => o,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
    };
    if let Some((n, to)) = &options.module {
        return match std::fs::write(to, render::module(*n, options.structure)) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: cannot write {}: {e}", to.display());
                ExitCode::from(2)
            }
        };
    }
    let names: Vec<String> = options
        .modes
        .iter()
        .map(|&n| options.structure.module_name(n))
        .collect();
    let mut files = vec![("lib.rs".to_string(), render::library(&names))];
    for (&n, name) in options.modes.iter().zip(&names) {
        let start = Instant::now();
        let text = match derive_in_child(n, &options.structure) {
            Ok(text) => text,
            Err(message) => {
                eprintln!("error: modes_per_link = {n}: {message}");
                return ExitCode::from(2);
            }
        };
        if options.timings {
            eprintln!(
                "modes_per_link = {n}: derived and emitted in {:.2} s",
                start.elapsed().as_secs_f64()
            );
        }
        files.push((format!("{name}.rs"), text));
    }
    let mut stale = false;
    for (name, text) in &files {
        let path = options.out.join(name);
        if options.check {
            let current = std::fs::read_to_string(&path).unwrap_or_default();
            if &current != text {
                stale = true;
                eprintln!(
                    "stale: {} differs from the generator's output",
                    path.display()
                );
                print_diff(&current, text);
            }
        } else if let Err(e) = std::fs::write(&path, text) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(2);
        } else {
            eprintln!("wrote {}", path.display());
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
fn derive_in_child(n: usize, structure: &Structure) -> Result<String, String> {
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot locate the codegen binary: {e}"))?;
    let to = std::env::temp_dir().join(format!(
        "flexarm-codegen-{}-modes{n}.rs",
        std::process::id()
    ));
    let mut command = std::process::Command::new(exe);
    if !structure.absent().is_empty() {
        command.args(["--without", &structure.absent().join(",")]);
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
