//! The subcommands of `flexarm`, one module each, and what they share: the result type and
//! how `--spec` finds the model specification.

use std::path::{Path, PathBuf};

use model_spec::{Spec, SpecError};

pub mod eval;
pub mod modal;
pub mod modes;
pub mod reproduce;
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

/// Where `--spec` looks when it is not given, relative to the current directory.
pub const DEFAULT_SPEC_PATH: &str = "model_spec/specs/paper.toml";

/// The spec named by `--spec`, or, without it, `model_spec/specs/paper.toml` under the
/// current directory if that file exists, else the embedded [`Spec::paper`]. A given path
/// that cannot be read or is invalid is an error naming the path.
pub fn load_spec(path: Option<&Path>) -> Result<Spec, SpecError> {
    match path {
        Some(path) => Spec::from_path(path),
        None => {
            let default = PathBuf::from(DEFAULT_SPEC_PATH);
            if default.is_file() {
                Spec::from_path(&default)
            } else {
                Ok(Spec::paper())
            }
        }
    }
}
