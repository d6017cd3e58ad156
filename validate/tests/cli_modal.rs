//! `flexarm modal` runs as a program: its frequencies are the continuous arm's (`flexarm
//! exact`) from above, within the assumed modes' error; the JSON has the documented shape
//! (flexible modes only, ascending, one record per mode), follows `--modes`, `--payload-kg`
//! and `--theta2`, and bad input exits with 2.

mod common;
use common::{flexarm, json, numbers};

fn ascending(values: &[f64]) -> bool {
    values.windows(2).all(|pair| pair[0] <= pair[1])
}

#[test]
fn json_has_the_documented_shape_with_flexible_modes_ascending() {
    let document = json(&["modal", "--json"]);
    let free = &document["hubs_free"];
    let clamped = &document["hubs_clamped"];
    let undamped = numbers(&free["undamped_hz"]);
    let damped = numbers(&free["damped_hz"]);
    let ratio = numbers(&free["damping_ratio"]);
    let clamped_undamped = numbers(&clamped["undamped_hz"]);
    assert_eq!(undamped.len(), 4, "2 modes per link, flexible only");
    assert_eq!(clamped_undamped.len(), 4);
    assert_eq!(damped.len(), ratio.len());
    // One record per undamped mode, in the same order, its damped partner (or null) among
    // the damped lists.
    for (condition, undamped) in [
        ("hubs_free", &undamped),
        ("hubs_clamped", &clamped_undamped),
    ] {
        let records = document[condition]["modes"].as_array().expect("modes");
        assert_eq!(records.len(), undamped.len(), "{condition}");
        let damped = numbers(&document[condition]["damped_hz"]);
        let ratios = numbers(&document[condition]["damping_ratio"]);
        let mut partnered = 0;
        for (record, &frequency) in records.iter().zip(undamped.iter()) {
            assert_eq!(record["undamped_hz"].as_f64(), Some(frequency));
            match (
                record["damped_hz"].as_f64(),
                record["damping_ratio"].as_f64(),
            ) {
                (Some(hz), Some(zeta)) => {
                    partnered += 1;
                    let k = damped.iter().position(|&d| d == hz).expect("listed");
                    assert_eq!(ratios[k], zeta);
                    // A damped frequency lies below its undamped one: ω_d = ω √(1 − ζ²).
                    let expected = frequency * (1.0 - zeta * zeta).sqrt();
                    assert!(
                        (hz - expected).abs() <= 0.05 * frequency,
                        "{hz} vs {expected}"
                    );
                }
                (None, None) => {}
                other => panic!("{condition}: half a record {other:?}"),
            }
        }
        assert_eq!(
            partnered,
            damped.len(),
            "{condition}: every damped mode has its record"
        );
    }
    let links: Vec<u64> = free["modes"]
        .as_array()
        .expect("modes")
        .iter()
        .map(|record| record["link"].as_u64().expect("link"))
        .collect();
    assert_eq!(
        links.iter().filter(|&&link| link == 1).count(),
        2,
        "{links:?}"
    );
    assert_eq!(
        links.iter().filter(|&&link| link == 2).count(),
        2,
        "{links:?}"
    );
    for values in [&undamped, &damped, &clamped_undamped] {
        assert!(ascending(values), "{values:?}");
        assert!(
            values.iter().all(|&f| f > 0.0),
            "no rigid (zero) mode: {values:?}"
        );
    }
    assert!(ratio.iter().all(|&z| z > 0.0 && z < 1.0), "{ratio:?}");
    // Freeing the hubs stiffens nothing: the lowest flexible mode rises above the clamped one.
    assert!(undamped[0] > clamped_undamped[0]);
}

/// Rayleigh–Ritz: every assumed-modes frequency lies above the continuous arm's; with the
/// `hinged` basis and 2 modes per link the four lowest hubs-free frequencies are within 1e-4
/// of it (docs/ACCURACY.md), and with `physical` within 40 % (its second link-1 mode is the
/// far one with the hubs free).
#[test]
fn frequencies_lie_above_the_continuous_arms_and_converge_to_them() {
    for payload in ["0", "0.1"] {
        let exact = json(&["exact", "--json", "--payload-kg", payload]);
        for (preset, tolerance) in [("hinged", 1e-4), ("physical", 0.4)] {
            let modal = json(&[
                "modal",
                "--json",
                "--payload-kg",
                payload,
                "--tip-loads",
                preset,
            ]);
            for (condition, exact_key) in [
                ("hubs_free", "hubs_free_hz"),
                ("hubs_clamped", "hubs_clamped_hz"),
            ] {
                let assumed = numbers(&modal[condition]["undamped_hz"]);
                let reference = numbers(&exact[exact_key]);
                for (k, (&a, &e)) in assumed.iter().zip(&reference).enumerate() {
                    assert!(
                        a >= e * (1.0 - 1e-9),
                        "{preset} {condition} mode {}: {a} < {e}",
                        k + 1
                    );
                    if condition == "hubs_free" {
                        assert!(
                            (a - e) / e <= tolerance,
                            "{preset} {payload} kg mode {}: {a} vs exact {e}",
                            k + 1
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_mode_count_follows_modes() {
    for (modes, count) in [("1", 2), ("2", 4), ("3", 6)] {
        let document = json(&["modal", "--json", "--modes", modes]);
        assert_eq!(numbers(&document["hubs_free"]["undamped_hz"]).len(), count);
        assert_eq!(
            numbers(&document["hubs_clamped"]["undamped_hz"]).len(),
            count
        );
    }
}

#[test]
fn a_payload_lowers_the_frequencies_and_theta2_changes_them() {
    let bare = numbers(&json(&["modal", "--json"])["hubs_free"]["undamped_hz"]);
    let loaded =
        numbers(&json(&["modal", "--json", "--payload-kg", "0.1"])["hubs_free"]["undamped_hz"]);
    assert!(loaded[1] < bare[1], "{loaded:?} vs {bare:?}");
    let bent = numbers(&json(&["modal", "--json", "--theta2", "1.2"])["hubs_free"]["undamped_hz"]);
    assert!(
        bent.iter()
            .zip(&bare)
            .any(|(a, b)| (a - b).abs() > 1e-6 * b),
        "{bent:?} vs {bare:?}"
    );
}

#[test]
fn the_readable_form_names_both_hub_conditions() {
    let output = flexarm(&["modal"]);
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("hubs free"), "{text}");
    assert!(text.contains("hubs clamped"), "{text}");
}

#[test]
fn bad_input_exits_with_two() {
    for args in [
        vec!["modal", "--theta2", "nan"],
        vec!["modal", "--modes", "7"],
        vec!["modal", "--spec", "no/such/spec.toml"],
    ] {
        let output = flexarm(&args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
    }
}
