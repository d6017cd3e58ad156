//! The figures in `docs/figures/` are what `flexarm reproduce --docs` writes now: the test runs
//! the command into a temporary directory and compares every SVG with the committed one byte
//! for byte (SVG output is deterministic; the PNGs are rasterisations of the same drawing and
//! are not compared). `docs/figures/` holds exactly the files the command writes, so a figure
//! nothing writes any more cannot linger there.
//!
//! After an intended change of a figure: `cargo run --release -p validate --bin flexarm --
//! reproduce --docs` rewrites `docs/figures/`.

mod common;
use common::flexarm;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn file_names(directory: &Path) -> BTreeSet<String> {
    std::fs::read_dir(directory)
        .unwrap_or_else(|e| panic!("{}: {e}", directory.display()))
        .map(|entry| {
            entry
                .expect("entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

#[test]
fn the_committed_docs_figures_are_what_reproduce_docs_writes() {
    let out: PathBuf =
        std::env::temp_dir().join(format!("flexarm_docs_figures_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let output = flexarm(&["reproduce", "--docs", "--out", out.to_str().unwrap()]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let committed_directory = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/figures");
    let written = file_names(&out);
    let committed = file_names(&committed_directory);
    assert_eq!(
        committed, written,
        "docs/figures/ must hold exactly what `flexarm reproduce --docs` writes"
    );
    let svgs: Vec<&String> = written
        .iter()
        .filter(|name| name.ends_with(".svg"))
        .collect();
    assert!(svgs.len() >= 12, "{svgs:?}");
    let stale: Vec<&String> = svgs
        .into_iter()
        .filter(|name| {
            std::fs::read(out.join(name)).expect("fresh svg")
                != std::fs::read(committed_directory.join(name)).expect("committed svg")
        })
        .collect();
    assert!(
        stale.is_empty(),
        "docs/figures/ is stale: {stale:?} differ from what `flexarm reproduce --docs` writes \
         now; regenerate with `cargo run --release -p validate --bin flexarm -- reproduce --docs`"
    );
    let _ = std::fs::remove_dir_all(&out);
}
