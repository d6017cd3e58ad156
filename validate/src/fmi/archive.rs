//! The FMU archive: a zip (the `zip` crate, deflate) holding `modelDescription.xml`,
//! `binaries/<platform>/flexarm_arm.<ext>` (a copy of the `fmu` crate's shared library) and
//! `resources/spec.toml`.

use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use model_spec::Spec;
use zip::write::SimpleFileOptions;

use super::description::{model_description, MODEL_IDENTIFIER};
use super::{guid, spec_resource, SPEC_RESOURCE};

/// The file name cargo gives the `fmu` crate's shared library on this platform
/// (`libflexarm_fmu.so` on Linux).
pub fn library_file_name() -> String {
    format!(
        "{}flexarm_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
}

/// The FMI 2.0 platform folder of this build (`linux64`, `darwin64`, `win64`, …).
pub fn platform_folder() -> Result<&'static str, ArchiveError> {
    let bits = if cfg!(target_pointer_width = "64") {
        "64"
    } else {
        "32"
    };
    match (std::env::consts::OS, bits) {
        ("linux", "64") => Ok("linux64"),
        ("linux", _) => Ok("linux32"),
        ("macos", "64") => Ok("darwin64"),
        ("windows", "64") => Ok("win64"),
        ("windows", _) => Ok("win32"),
        (os, _) => Err(ArchiveError::UnsupportedPlatform { os }),
    }
}

/// Why the FMU could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    /// The shared library is not where it was looked for.
    #[error(
        "the FMU's shared library {} does not exist: build it with `cargo build --release -p fmu` \
         (it is looked for beside the flexarm executable unless --library names it)",
        .path.display()
    )]
    MissingLibrary {
        /// Where it was looked for.
        path: PathBuf,
    },
    /// FMI 2.0 names no platform folder for this operating system.
    #[error("FMI 2.0 has no platform folder for the operating system {os}")]
    UnsupportedPlatform {
        /// `std::env::consts::OS`.
        os: &'static str,
    },
    /// The FMU holds the two-link closed form; the spec's arm is not one it covers.
    #[error("the FMU: {0}")]
    Arm(#[from] crate::model::generated::BackendError),
    /// Reading the library or writing the archive failed.
    #[error("cannot {action} {}: {source}", .path.display())]
    Io {
        /// `read` or `write`.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The zip writer failed.
    #[error("cannot write the archive {}: {source}", .path.display())]
    Zip {
        /// The archive.
        path: PathBuf,
        /// The cause.
        source: zip::result::ZipError,
    },
}

/// What [`write_fmu`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WrittenFmu {
    /// The GUID of the model description.
    pub guid: String,
    /// The archive's size, bytes.
    pub bytes: u64,
    /// The platform folder of the binary.
    pub platform: &'static str,
}

/// Writes the FMU of `spec` to `out` with the shared library at `library`.
///
/// # Errors
/// [`ArchiveError::Arm`] for a spec the two-link closed form does not cover,
/// [`ArchiveError::MissingLibrary`] if `library` is not a file, the I/O and zip errors naming
/// the file.
pub fn write_fmu(spec: &Spec, library: &Path, out: &Path) -> Result<WrittenFmu, ArchiveError> {
    crate::model::generated::two_link_modes(spec)?;
    if !library.is_file() {
        return Err(ArchiveError::MissingLibrary {
            path: library.to_path_buf(),
        });
    }
    let platform = platform_folder()?;
    let binary = std::fs::read(library).map_err(|source| ArchiveError::Io {
        action: "read",
        path: library.to_path_buf(),
        source,
    })?;
    let spec_toml = spec_resource(spec);
    let guid = guid(&spec_toml);
    let description = model_description(spec, &guid);
    let io_error = |source| ArchiveError::Io {
        action: "write",
        path: out.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(out).map_err(io_error)?;
    let binary_name = format!(
        "binaries/{platform}/{MODEL_IDENTIFIER}{}",
        std::env::consts::DLL_SUFFIX
    );
    let spec_name = format!("resources/{SPEC_RESOURCE}");
    let entries: [(&str, &[u8]); 3] = [
        ("modelDescription.xml", description.as_bytes()),
        (&binary_name, &binary),
        (&spec_name, spec_toml.as_bytes()),
    ];
    let file = write_entries(file, &entries).map_err(|source| ArchiveError::Zip {
        path: out.to_path_buf(),
        source,
    })?;
    let bytes = file.metadata().map_err(io_error)?.len();
    Ok(WrittenFmu {
        guid,
        bytes,
        platform,
    })
}

/// The zip of `entries` (name, content), deflated.
fn write_entries<W: Write + Seek>(
    out: W,
    entries: &[(&str, &[u8])],
) -> Result<W, zip::result::ZipError> {
    let mut zip = zip::ZipWriter::new(out);
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        zip.start_file(*name, options)?;
        zip.write_all(bytes)?;
    }
    zip.finish()
}
