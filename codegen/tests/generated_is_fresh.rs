//! The committed `generated` crate is exactly what the generator produces now, and the
//! generator is deterministic.
//!
//! The generator runs as a subprocess, and the runs follow one another inside a single test:
//! Symbolica's restricted mode allows one Symbolica thread per user at a time, so two
//! generators must never run in parallel test threads.

use std::process::{Command, Output};

fn codegen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_codegen"))
        .args(args)
        .output()
        .expect("the codegen binary runs")
}

#[test]
fn generator_checks() {
    // Bad arguments are an error with exit code 2, not a panic.
    let bad = codegen(&["--modes", "7"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--modes"));

    // The committed code is fresh.
    let check = codegen(&["--check"]);
    assert!(
        check.status.success(),
        "generated/ is stale (run `cargo codegen` and commit):\n{}",
        String::from_utf8_lossy(&check.stderr)
    );

    // Two runs give byte-identical files.
    let dir = std::env::temp_dir().join(format!("flexarm-codegen-{}", std::process::id()));
    let mut texts = Vec::new();
    for run in 0..2 {
        let out = dir.join(run.to_string());
        std::fs::create_dir_all(&out).unwrap();
        let result = codegen(&["--modes", "2", "--out", out.to_str().unwrap()]);
        assert!(
            result.status.success(),
            "{}",
            String::from_utf8_lossy(&result.stderr)
        );
        texts.push(std::fs::read_to_string(out.join("modes2.rs")).unwrap());
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        texts[0] == texts[1],
        "two runs of the generator gave different modes2.rs"
    );
}
