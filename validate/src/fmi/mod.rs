//! The arm as an FMI 2.0 Functional Mock-up Unit (Model Exchange and Co-Simulation in one
//! archive): the variables and their value references ([`variables`], shared with the shared
//! library of the `fmu` crate), `modelDescription.xml` ([`description`]) and the archive
//! ([`archive`]). The library itself is generic: it reads the arm from the archive's
//! `resources/spec.toml` at instantiation, so `flexarm fmu` only writes the description, the
//! spec and a copy of the library into a zip.

pub mod archive;
pub mod description;
pub mod variables;

use model_spec::Spec;

/// The name of the spec inside the FMU's `resources/` folder.
pub const SPEC_RESOURCE: &str = "spec.toml";

/// The GUID that ties a model description to the spec the library reads: a name-based UUID
/// (version 5) of the crate version and the spec's TOML text, so that the library, which
/// computes it again from `resources/spec.toml`, refuses a description of another arm.
pub fn guid(spec_toml: &str) -> String {
    let name = format!("flexarm-fmu {}\n{spec_toml}", env!("CARGO_PKG_VERSION"));
    let uuid = uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, name.as_bytes());
    format!("{{{uuid}}}")
}

/// The spec as the FMU stores it: [`Spec::to_toml`], which reads back to an equal spec.
pub fn spec_resource(spec: &Spec) -> String {
    spec.to_toml()
}
