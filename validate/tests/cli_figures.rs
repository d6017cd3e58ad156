//! The figure options of `flexarm` run as a program: `modes --plot DIR` and `modal --plot DIR`
//! write their figures as SVG (with their text) and PNG; `simulate --animate FILE.gif` writes
//! a GIF with the requested frame count, frame size and frame delay; bad figure options
//! (`--fps 0`, a deflection scale that is not a positive number, a frame size out of range,
//! a path that cannot be written) are refused with `error: …` naming the option or the path,
//! and exit code 2.

mod common;
use common::flexarm;

use std::path::{Path, PathBuf};
use std::process::Output;

fn temporary_directory(name: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("flexarm_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&path);
    std::fs::create_dir_all(&path).expect("temporary directory");
    path
}

fn assert_success(output: &Output) {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

fn assert_refused(output: &Output, expected: &[&str]) {
    assert_eq!(output.status.code(), Some(2), "exit code");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.starts_with("error: "), "{stderr}");
    for text in expected {
        assert!(stderr.contains(text), "missing {text:?} in {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// The SVG text of `directory/<stem>.svg`, after checking that the PNG is there too.
fn svg_and_png(directory: &Path, stem: &str) -> String {
    let png = std::fs::read(directory.join(format!("{stem}.png"))).expect("png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png is a PNG");
    std::fs::read_to_string(directory.join(format!("{stem}.svg"))).expect("svg")
}

#[test]
fn modes_plot_writes_one_figure_per_link_with_the_roots_in_the_legend() {
    let out = temporary_directory("modes_plot");
    let output = flexarm(&["modes", "--plot", out.to_str().unwrap()]);
    assert_success(&output);
    for link in [1, 2] {
        let svg = svg_and_png(&out, &format!("modes_link{link}"));
        for text in [
            format!("Mode shapes of link {link}"),
            "mode 1: βl = ".to_string(),
            "mode 2: βl = ".to_string(),
            " Hz".to_string(),
        ] {
            assert!(svg.contains(&text), "modes_link{link}.svg lacks {text:?}");
        }
    }
    // The table still goes to standard output.
    assert!(String::from_utf8_lossy(&output.stdout).contains("βl"));
}

#[test]
fn modal_plot_writes_the_free_and_clamped_modes_with_frequency_and_damping() {
    let out = temporary_directory("modal_plot");
    let output = flexarm(&["modal", "--plot", out.to_str().unwrap(), "--theta2", "0.5"]);
    assert_success(&output);
    for (stem, title) in [
        ("modal_hubs_free", "hubs free"),
        ("modal_hubs_clamped", "hubs clamped"),
    ] {
        let svg = svg_and_png(&out, stem);
        assert!(svg.contains(title), "{stem}: title");
        assert!(svg.contains("θ2 = 0.5 rad"), "{stem}: configuration");
        assert!(
            svg.contains("15 % of l1 + l2"),
            "{stem}: the deflection scale"
        );
        for mode in 1..=4 {
            assert!(
                svg.contains(&format!("mode {mode}: f = ")),
                "{stem}: mode {mode}"
            );
        }
        assert!(svg.contains("ζ = "), "{stem}: damping ratio");
    }
}

/// Frame count, width, height and delays (cs) of a GIF file.
fn gif_frames(path: &Path) -> (usize, u16, u16, Vec<u16>) {
    let file = std::fs::File::open(path).expect("gif file");
    let mut decoder = gif::DecodeOptions::new()
        .read_info(file)
        .expect("a GIF header");
    let (width, height) = (decoder.width(), decoder.height());
    let mut delays = Vec::new();
    while let Some(frame) = decoder.read_next_frame().expect("a frame") {
        assert_eq!((frame.width, frame.height), (width, height), "full frames");
        delays.push(frame.delay);
    }
    (delays.len(), width, height, delays)
}

#[test]
fn simulate_animate_writes_the_requested_frames_at_the_requested_size() {
    let out = temporary_directory("animate");
    let gif = out.join("run.gif");
    // 0.6 s at 10 fps: frames at 0, 0.1, …, 0.6 s.
    let output = flexarm(&[
        "simulate",
        "--duration",
        "0.6",
        "--animate",
        gif.to_str().unwrap(),
        "--fps",
        "10",
        "--scale",
        "5",
        "--size",
        "320x240",
    ]);
    assert_success(&output);
    let (frames, width, height, delays) = gif_frames(&gif);
    assert_eq!(frames, 7);
    assert_eq!((width, height), (320, 240));
    assert!(delays.iter().all(|&delay| delay == 10), "{delays:?}");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("7 frames"), "{stdout}");
    // Without --out the CSV is not printed when animating.
    assert!(!stdout.contains("theta1"), "{stdout}");
}

#[test]
fn bad_animation_options_are_refused_with_the_option_named() {
    let out = temporary_directory("animate_bad");
    let gif = out.join("run.gif");
    let gif = gif.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["simulate", "--duration", "0.2", "--animate", gif];
        args.extend_from_slice(extra);
        flexarm(&args)
    };
    assert_refused(&run(&["--fps", "0"]), &["--fps", "got 0"]);
    assert_refused(&run(&["--fps", "51"]), &["--fps"]);
    assert_refused(&run(&["--scale", "0"]), &["--scale", "positive"]);
    assert_refused(&run(&["--scale", "-2"]), &["--scale"]);
    assert_refused(&run(&["--scale", "NaN"]), &["--scale"]);
    assert_refused(&run(&["--size", "10x10"]), &["--size"]);
    assert_refused(&run(&["--size", "wide"]), &["--size"]);
    assert!(
        !Path::new(gif).exists(),
        "nothing written for refused options"
    );
    // A file in a directory that does not exist cannot be written.
    let missing = out.join("no such directory").join("run.gif");
    assert_refused(
        &flexarm(&["simulate", "--animate", missing.to_str().unwrap()]),
        &["cannot create", "no such directory"],
    );
    // --fps and --scale belong to --animate.
    assert_eq!(flexarm(&["simulate", "--fps", "10"]).status.code(), Some(2));
}

#[test]
fn plot_directories_that_cannot_be_written_are_errors() {
    let out = temporary_directory("plot_bad");
    // A regular file where the directory should be.
    let file = out.join("a file");
    std::fs::write(&file, "").expect("file");
    for command in ["modes", "modal"] {
        assert_refused(
            &flexarm(&[command, "--plot", file.to_str().unwrap()]),
            &["cannot create", "a file"],
        );
    }
}
