//! The committed `generated` crate is exactly what the generator produces now, the generator
//! is deterministic, and no subset run can leave the committed crate broken.
//!
//! The generator runs as a subprocess, and the runs follow one another inside a single test:
//! Symbolica's restricted mode allows one Symbolica thread per user at a time, so two
//! generators must never run in parallel test threads.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn codegen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_codegen"))
        .args(args)
        .output()
        .expect("the codegen binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn committed_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../generated/src")
}

/// The names of the files in `dir`, sorted.
fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn generator_checks() {
    // Bad arguments are an error with exit code 2 naming the option, not a panic.
    let bad = codegen(&["--modes", "7"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--modes"), "{}", stderr(&bad));
    let bad = codegen(&["--without", "gearbox"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--without"), "{}", stderr(&bad));
    let bad = codegen(&["--kinematics", "curved"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--kinematics"), "{}", stderr(&bad));

    // A module the committed crate does not declare is refused in generated/src (before any
    // derivation), with the way out named; nothing is written there.
    let before = file_names(&committed_dir());
    for args in [
        &["--modes", "1", "--without", "payload_inertia"][..],
        &["--modes", "4"][..],
        &["--modes", "4", "--kinematics", "foreshortened"][..],
        &["--check", "--modes", "1", "--without", "hub_inertias"][..],
    ] {
        let refused = codegen(args);
        assert_eq!(
            refused.status.code(),
            Some(2),
            "{args:?}: {}",
            stderr(&refused)
        );
        assert!(
            stderr(&refused).contains("not a module of the committed `generated` crate")
                && stderr(&refused).contains("--out DIR"),
            "{args:?}: {}",
            stderr(&refused)
        );
    }
    assert_eq!(file_names(&committed_dir()), before);

    // The committed code is fresh: the modules of both kinematics and lib.rs.
    let check = codegen(&["--check"]);
    assert!(
        check.status.success(),
        "generated/ is stale (run `cargo codegen` and commit):\n{}",
        stderr(&check)
    );

    // A subset run writes the committed lib.rs (all modules) and the module it derives: the
    // check of a subset passes. Its modes2.rs is a second derivation in a fresh process,
    // byte-identical to the committed one, so the generator is deterministic.
    let subset = codegen(&["--check", "--modes", "2", "--kinematics", "paper"]);
    assert!(
        subset.status.success(),
        "`--check --modes 2` reports the committed crate as stale:\n{}",
        stderr(&subset)
    );

    // Elsewhere (--out), lib.rs declares the modules derived in that run, so the directory is
    // a crate source of its own, reduced structures included. Its modes1_foreshortened.rs is
    // a second derivation of the committed one, byte-identical.
    let dir = std::env::temp_dir().join(format!("flexarm-codegen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.to_str().unwrap();
    let full = codegen(&["--modes", "1", "--out", out]);
    assert!(full.status.success(), "{}", stderr(&full));
    let library = std::fs::read_to_string(dir.join("lib.rs")).unwrap();
    assert!(library.contains("pub mod modes1;") && !library.contains("pub mod modes2;"));
    assert!(library.contains("pub const MODULES: [usize; 1] = [1];"));
    assert!(library.contains("pub const FORESHORTENED_MODULES: [usize; 1] = [1];"));
    for name in ["modes1.rs", "modes1_foreshortened.rs"] {
        assert_eq!(
            std::fs::read_to_string(dir.join(name)).unwrap(),
            std::fs::read_to_string(committed_dir().join(name)).unwrap(),
            "{name} written with --out differs from the committed one"
        );
    }
    let reduced = codegen(&[
        "--modes",
        "1",
        "--kinematics",
        "paper",
        "--without",
        "payload_inertia",
        "--out",
        out,
    ]);
    assert!(reduced.status.success(), "{}", stderr(&reduced));
    let library = std::fs::read_to_string(dir.join("lib.rs")).unwrap();
    assert!(library.contains("pub mod modes1_without_payload_inertia;"));
    assert!(library.contains("use $crate::modes1_without_payload_inertia as $module;"));
    assert!(library.contains("pub const FORESHORTENED_MODULES: [usize; 0] = [];"));
    let module = std::fs::read_to_string(dir.join("modes1_without_payload_inertia.rs")).unwrap();
    assert!(!module.contains("pub jp: f64"), "J_p is still a parameter");
    std::fs::remove_dir_all(&dir).ok();
}
