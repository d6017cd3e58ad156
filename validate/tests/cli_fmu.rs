//! `flexarm fmu`: the archive holds the description, the library it was given (under the
//! model identifier, in this platform's folder) and the spec with the options applied, whose
//! GUID the description carries; bad input is an `error: …` naming it with exit code 2. The
//! FMU itself is run by FMPy in `python/tests/test_fmu.py`.

mod common;
use std::io::Read;

use common::flexarm;
use model_spec::Spec;
use validate::fmi::variables::variables;

/// The entries of the zip at `path`, by name.
fn entries(path: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let file = std::fs::File::open(path).expect("the FMU exists");
    let mut archive = zip::ZipArchive::new(file).expect("a zip archive");
    (0..archive.len())
        .map(|index| {
            let mut entry = archive.by_index(index).expect("an entry");
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).expect("readable");
            (entry.name().to_string(), bytes)
        })
        .collect()
}

#[test]
fn the_archive_holds_the_description_the_library_and_the_spec_with_the_options() {
    let directory = std::env::temp_dir().join(format!("flexarm-cli-fmu-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("temporary directory");
    let library = directory.join("library.so");
    std::fs::write(&library, b"the library's bytes").expect("written");
    let out = directory.join("arm.fmu");
    let output = flexarm(&[
        "fmu",
        "--payload-kg",
        "0.04",
        "--modes",
        "3",
        "--tip-loads",
        "hinged",
        "--library",
        library.to_str().expect("UTF-8"),
        "--out",
        out.to_str().expect("UTF-8"),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let files = entries(&out);
    let names: Vec<&str> = files.iter().map(|(name, _)| name.as_str()).collect();
    let platform = validate::fmi::archive::platform_folder().expect("a platform of FMI 2.0");
    let binary = format!(
        "binaries/{platform}/flexarm_arm{}",
        std::env::consts::DLL_SUFFIX
    );
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            binary.as_str(),
            "resources/spec.toml"
        ]
    );
    assert_eq!(files[1].1, b"the library's bytes");
    let spec_toml = String::from_utf8(files[2].1.clone()).expect("UTF-8");
    let spec = Spec::from_toml_str(&spec_toml).expect("the stored spec reads back");
    let expected = Spec::paper()
        .with_payload_mass(0.04)
        .and_then(|spec| spec.with_modes_per_link(3))
        .expect("valid")
        .with_tip_loads(model_spec::TipLoadPreset::Hinged);
    assert_eq!(spec, expected);
    let description = String::from_utf8(files[0].1.clone()).expect("UTF-8");
    let guid = validate::fmi::guid(&spec_toml);
    assert!(description.contains(&format!("guid=\"{guid}\"")));
    // Every variable once, numbered from 0 in the list's order.
    let list = variables(&spec);
    assert_eq!(description.matches("<ScalarVariable ").count(), list.len());
    for (reference, variable) in list.iter().enumerate() {
        assert!(description.contains(&format!(
            "name=\"{}\" valueReference=\"{reference}\"",
            variable.name
        )));
    }
    assert!(description.contains("<Real unit=\"kg\" start=\"0.04\"/>"));
    std::fs::remove_dir_all(&directory).expect("removed");
}

#[test]
fn a_missing_library_and_an_unsupported_mode_count_are_errors() {
    let directory =
        std::env::temp_dir().join(format!("flexarm-cli-fmu-errors-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("temporary directory");
    let out = directory.join("arm.fmu");
    let out = out.to_str().expect("UTF-8");
    let missing = directory.join("missing.so");
    let output = flexarm(&[
        "fmu",
        "--library",
        missing.to_str().expect("UTF-8"),
        "--out",
        out,
    ]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("does not exist: build it with `cargo build --release -p fmu`"),
        "{stderr}"
    );
    let output = flexarm(&["fmu", "--modes", "5", "--out", out]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("no generated closed-form module for 5 modes per link"),
        "{stderr}"
    );
    assert!(!std::path::Path::new(out).exists());
    std::fs::remove_dir_all(&directory).expect("removed");
}
