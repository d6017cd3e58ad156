//! `flexarm fmu`: the arm as an FMI 2.0 FMU (Model Exchange and Co-Simulation) for Simulink,
//! Modelica tools and Python co-simulation. The spec, with the options applied, goes into the
//! archive's `resources/`; the shared library is the `fmu` crate's, found beside the
//! `flexarm` executable (cargo puts both in the same target directory).

use std::path::{Path, PathBuf};

use clap::Args;
use model_spec::ModalModel;

use super::{CliResult, ModelArgs};
use validate::fmi::archive::{library_file_name, write_fmu};

/// Options of `flexarm fmu`.
#[derive(Debug, Args)]
pub struct FmuArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The `fmu` crate's shared library to pack [default: `libflexarm_fmu.so` beside the
    /// flexarm executable].
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
    /// The FMU to write.
    #[arg(long, value_name = "FILE.fmu")]
    pub out: PathBuf,
}

/// The `fmu` crate's shared library beside the running executable.
fn library_beside_executable() -> Result<PathBuf, Box<dyn std::error::Error + Send + Sync>> {
    let executable = std::env::current_exe()
        .map_err(|error| format!("cannot locate the flexarm executable: {error}"))?;
    let directory = executable.parent().unwrap_or(Path::new("."));
    Ok(directory.join(library_file_name()))
}

/// Runs `flexarm fmu`.
pub fn run(args: &FmuArgs) -> CliResult {
    let spec = args.model.spec()?;
    // The model must exist (a generated module for its modes, mode shapes for its tip loads)
    // before it is exported; the library builds it again at instantiation.
    let model = ModalModel::new(&spec)?;
    validate::with_arm!(&model, DOF, |_arm| ())?;
    let library = match &args.library {
        Some(path) => path.clone(),
        None => library_beside_executable()?,
    };
    let written = write_fmu(&spec, &library, &args.out)?;
    println!(
        "wrote {} ({} bytes; FMI 2.0 Model Exchange and Co-Simulation, {}; {} modes per link, \
         tip loads {}, payload {} kg; guid {})",
        args.out.display(),
        written.bytes,
        written.platform,
        spec.modes_per_link,
        spec.tip_loads,
        spec.payload.mass,
        written.guid
    );
    Ok(())
}
