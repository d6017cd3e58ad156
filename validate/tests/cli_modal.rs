//! `flexarm modal` runs as a program: the JSON has the documented shape (flexible modes only,
//! ascending), follows `--modes`, `--payload-kg` and `--theta2`, and bad input exits with 2.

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
    assert!(!damped.is_empty() && damped.len() <= 4);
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
