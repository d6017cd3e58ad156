//! Arms of one to four links: the spec reads 1 to 4 `[[link]]` tables with one hub entry per
//! link and one motor mass per joint after the first, refuses any other count naming the
//! field and the number expected, keeps a two-link spec and its serialised form as they
//! were, and the tip-load presets generalise (MODEL.md "Chains of one to four links").

use std::path::Path;

use model_spec::{ModalModel, ModesPerLink, Spec, TipLoad, TipLoadPreset};

const PAPER: &str = include_str!("../specs/paper.toml");
const ONE_LINK: &str = include_str!("../specs/one_link.toml");
const THREE_LINKS: &str = include_str!("../specs/three_links.toml");

const TABLE_ONE_LINK: &str = "[[link]]\nrho = 0.2\nei = 1.0\nlength = 0.5\n";

/// A spec of `links` Table I links with the given `[hub]` table body and extra top-level
/// lines.
fn chain(links: usize, top: &str, hub: &str) -> String {
    format!(
        "name = \"chain\"\n{top}\n{}\n[hub]\n{hub}\n",
        TABLE_ONE_LINK.repeat(links)
    )
}

fn spec_error(text: &str) -> String {
    match Spec::from_toml_str(text) {
        Ok(spec) => panic!("accepted an invalid spec: {spec:?}"),
        Err(error) => error.to_string(),
    }
}

#[test]
fn the_shipped_one_and_three_link_specs_parse_as_table_one_repeated() {
    let table_one = Spec::paper();
    for (text, path, links) in [
        (ONE_LINK, "specs/one_link.toml", 1),
        (THREE_LINKS, "specs/three_links.toml", 3),
    ] {
        let spec = Spec::from_toml_str(text).unwrap();
        let on_disk = Spec::from_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap();
        assert_eq!(spec, on_disk);
        assert_eq!(spec.links, vec![table_one.links[0]; links]);
        assert_eq!(spec.hub.inertia, vec![0.02; links]);
        assert_eq!(spec.hub.gear_ratio, vec![1.0; links]);
        assert_eq!(spec.hub.motor_mass, vec![1.0; links - 1]);
        assert_eq!(spec.payload, table_one.payload);
        assert_eq!(spec.damping, table_one.damping);
        assert_eq!(spec.modes_per_link, ModesPerLink::Every(2));
    }
}

#[test]
fn a_two_link_spec_with_motor_mass_is_the_spec_with_motor2_mass() {
    let listed = PAPER.replace("motor2_mass = 1.0", "motor_mass = [1.0]");
    assert_ne!(listed, PAPER);
    assert_eq!(Spec::from_toml_str(&listed).unwrap(), Spec::paper());
}

#[test]
fn a_two_link_spec_serialises_as_before_with_motor2_mass() {
    let spec = Spec::paper().with_payload_mass(0.1).unwrap();
    let json = serde_json::to_value(&spec).unwrap();
    assert_eq!(
        json["hub"],
        serde_json::json!({"inertia": [0.02, 0.02], "gear_ratio": [1.0, 1.0], "motor2_mass": 1.0})
    );
    assert_eq!(json["modes_per_link"], serde_json::json!(2));
    let toml = spec.to_toml();
    assert!(toml.contains("\ninertia = [0.02, 0.02]\n"), "{toml}");
    assert!(toml.contains("\nmotor2_mass = 1.0\n"), "{toml}");
    assert!(!toml.contains("motor_mass"), "{toml}");
}

#[test]
fn one_and_three_link_specs_round_trip_through_toml_and_serialise_motor_mass() {
    let mut three = Spec::from_toml_str(THREE_LINKS).unwrap();
    three.modes_per_link = ModesPerLink::PerLink(vec![3, 2, 1]);
    three.validate().unwrap();
    let one = Spec::from_toml_str(ONE_LINK)
        .unwrap()
        .with_payload_mass(0.05)
        .unwrap();
    for spec in [three, one] {
        assert_eq!(Spec::from_toml_str(&spec.to_toml()).unwrap(), spec);
        let json = serde_json::to_value(&spec).unwrap();
        assert_eq!(
            json["hub"]["motor_mass"].as_array().unwrap().len(),
            spec.links.len() - 1
        );
        assert!(json["hub"].get("motor2_mass").is_none());
    }
}

#[test]
fn modes_per_link_is_one_count_or_one_count_per_link() {
    let spec = Spec::from_toml_str(&chain(
        3,
        "modes_per_link = [3, 2, 1]",
        "inertia = [0.02, 0.02, 0.02]\nmotor_mass = [1.0, 1.0]",
    ))
    .unwrap();
    assert_eq!(spec.modes_per_link, ModesPerLink::PerLink(vec![3, 2, 1]));
    let model = ModalModel::new(&spec).unwrap();
    let counts: Vec<usize> = model.links.iter().map(|link| link.modes.len()).collect();
    assert_eq!(counts, [3, 2, 1]);
    // A list of equal counts is the one count.
    let equal = Spec::from_toml_str(&chain(
        3,
        "modes_per_link = [2, 2, 2]",
        "inertia = [0.02, 0.02, 0.02]\nmotor_mass = [1.0, 1.0]",
    ))
    .unwrap();
    let three = Spec::from_toml_str(THREE_LINKS).unwrap();
    assert_eq!(
        (&equal.modes_per_link, &equal.links),
        (&three.modes_per_link, &three.links)
    );
    assert_eq!(equal.modes_per_link.to_string(), "2");
}

#[test]
fn a_wrong_number_of_links_or_entries_is_refused_naming_the_field_and_the_count_expected() {
    let three_hubs = "inertia = [0.02, 0.02, 0.02]\nmotor_mass = [1.0, 1.0]";
    for (text, expected) in [
        (
            chain(
                5,
                "",
                "inertia = [0.02, 0.02, 0.02, 0.02, 0.02]\nmotor_mass = [1.0, 1.0, 1.0, 1.0]",
            ),
            "link: must be 1 to 4 [[link]] tables (base to tip), got 5 tables",
        ),
        (
            chain(3, "", "inertia = [0.02, 0.02]\nmotor_mass = [1.0, 1.0]"),
            "hub.inertia: 2 entries for 3 links; expected 3",
        ),
        (
            chain(
                3,
                "",
                "inertia = [0.02, 0.02, 0.02]\ngear_ratio = [1.0]\nmotor_mass = [1.0, 1.0]",
            ),
            "hub.gear_ratio: 1 entry for 3 links; expected 3",
        ),
        (
            chain(3, "", "inertia = [0.02, 0.02, 0.02]\nmotor_mass = [1.0]"),
            "hub.motor_mass: 1 entry for 3 links; expected 2",
        ),
        (
            chain(1, "", "inertia = [0.02]\nmotor_mass = [1.0]"),
            "hub.motor_mass: 1 entry for 1 link; expected 0",
        ),
        (
            chain(3, "modes_per_link = [2, 2]", three_hubs),
            "modes_per_link: 2 entries for 3 links; expected 3",
        ),
        (
            chain(3, "modes_per_link = [2, 0, 2]", three_hubs),
            "modes_per_link[2]: must be in 1..=6, got 0",
        ),
        (
            chain(
                3,
                "",
                "inertia = [0.02, 0.02, 0.02]\nmotor_mass = [1.0, -1.0]",
            ),
            "hub.motor_mass[2]: must be >= 0, got -1",
        ),
        (
            chain(
                3,
                "",
                "inertia = [0.02, 0.02, -0.02]\nmotor_mass = [1.0, 1.0]",
            ),
            "hub.inertia[3]: must be >= 0, got -0.02",
        ),
    ] {
        assert_eq!(spec_error(&text), expected);
    }
}

#[test]
fn motor_masses_are_given_once_under_the_key_that_fits_the_links() {
    let both = PAPER.replace("motor2_mass = 1.0", "motor2_mass = 1.0\nmotor_mass = [1.0]");
    let message = spec_error(&both);
    assert!(
        message.starts_with("hub: ")
            && message.contains("motor2_mass")
            && message.contains("motor_mass = "),
        "{message}"
    );
    let message = spec_error(&chain(
        3,
        "",
        "inertia = [0.02, 0.02, 0.02]\nmotor2_mass = 1.0",
    ));
    assert!(
        message.starts_with("hub.motor2_mass: ")
            && message.contains("hub.motor_mass")
            && message.contains("3 links"),
        "{message}"
    );
    let message = spec_error(&chain(3, "", "inertia = [0.02, 0.02, 0.02]"));
    assert_eq!(
        message,
        "hub.motor_mass: missing; give [M_h2, M_h3] (2 entries, the motors at joints 2 to 3) for 3 links"
    );
    let message = spec_error(&PAPER.replace("motor2_mass = 1.0", ""));
    assert!(message.starts_with("hub.motor2_mass: missing"), "{message}");
}

#[test]
fn as_printed_is_the_two_link_paper_s_and_is_refused_for_other_link_counts() {
    let text = THREE_LINKS.replace("tip_loads = \"physical\"", "tip_loads = \"as_printed\"");
    assert_ne!(text, THREE_LINKS);
    assert!(spec_error(&text).starts_with("tip_loads: \"as_printed\" is eqs. 24-25"));
    let one = Spec::from_toml_str(ONE_LINK)
        .unwrap()
        .with_tip_loads(TipLoadPreset::AsPrinted);
    assert_eq!(one.tip_loads().unwrap_err().field(), Some("tip_loads"));
}

/// The two-link presets as MODEL.md's "Tip loads" writes them, term by term in the order
/// the formulas read.
fn two_link_formulas(spec: &Spec) -> [TipLoad; 2] {
    let m2 = spec.links[1].mass();
    let l2 = spec.links[1].length;
    let (mh2, jh2) = (spec.hub.motor_mass[0], spec.hub.inertia[1]);
    let (mp, jp) = (spec.payload.mass, spec.payload.inertia);
    let payload = TipLoad {
        mass: mp,
        inertia: jp,
    };
    match spec.tip_loads {
        TipLoadPreset::Physical => [
            TipLoad {
                mass: mh2 + m2 + mp,
                inertia: jh2 + m2 * (l2 * l2) / 3.0 + (jp + mp * (l2 * l2)),
            },
            payload,
        ],
        TipLoadPreset::Hinged => [
            TipLoad {
                mass: mh2 + m2 + mp,
                inertia: 0.0,
            },
            payload,
        ],
        TipLoadPreset::AsPrinted => [
            TipLoad {
                mass: m2 + mp,
                inertia: m2 * (l2 * l2) / 3.0 + jh2 + (jp + mp * (l2 * l2)),
            },
            TipLoad {
                mass: mp,
                inertia: jp + mp * (l2 * l2),
            },
        ],
    }
}

#[test]
fn two_link_tip_loads_are_the_two_link_formulas_to_the_bit() {
    for preset in TipLoadPreset::ALL {
        for (payload, inertia, length) in [(0.0, 0.0, 0.5), (0.1, 3e-4, 0.5), (0.037, 1.1e-3, 0.73)]
        {
            let mut spec = Spec::paper()
                .with_payload_mass(payload)
                .unwrap()
                .with_tip_loads(preset);
            spec.payload.inertia = inertia;
            spec.links[1].length = length;
            spec.hub.motor_mass = vec![0.61];
            spec.hub.inertia = vec![0.02, 0.013];
            let loads = spec.tip_loads().unwrap();
            let expected = two_link_formulas(&spec);
            for (link, (load, want)) in loads.iter().zip(&expected).enumerate() {
                assert_eq!(
                    load.mass.to_bits(),
                    want.mass.to_bits(),
                    "{preset} link {}",
                    link + 1
                );
                assert_eq!(
                    load.inertia.to_bits(),
                    want.inertia.to_bits(),
                    "{preset} link {}",
                    link + 1
                );
            }
        }
    }
}

/// Everything beyond link `i`'s tip summed directly: each motor and the payload at its
/// distance `d` from the tip (`M d²`), each later link a rod from `d` to `d + l`
/// (`m (d² + d l + l²/3)`), each hub and the payload's own inertia.
fn outboard_body(spec: &Spec, i: usize) -> TipLoad {
    let (mut mass, mut inertia, mut d) = (0.0, 0.0, 0.0);
    for j in i + 1..spec.links.len() {
        let (motor, hub) = (spec.hub.motor_mass[j - 1], spec.hub.inertia[j]);
        let link = spec.links[j];
        let (m, l) = (link.mass(), link.length);
        mass += motor + m;
        inertia += hub + motor * d * d + m * (d * d + d * l + l * l / 3.0);
        d += l;
    }
    mass += spec.payload.mass;
    inertia += spec.payload.inertia + spec.payload.mass * d * d;
    TipLoad { mass, inertia }
}

#[test]
fn physical_welds_everything_beyond_each_tip_and_hinged_keeps_only_its_mass() {
    let four = chain(
        4,
        "",
        "inertia = [0.02, 0.011, 0.007, 0.003]\nmotor_mass = [1.0, 0.6, 0.35]",
    );
    let mut spec = Spec::from_toml_str(&four)
        .unwrap()
        .with_payload_mass(0.08)
        .unwrap();
    spec.payload.inertia = 2e-4;
    spec.links[2].length = 0.35;
    spec.links[3].rho = 0.13;
    let physical = spec.tip_loads().unwrap();
    let hinged = spec
        .with_tip_loads(TipLoadPreset::Hinged)
        .tip_loads()
        .unwrap();
    for i in 0..4 {
        let direct = outboard_body(&spec, i);
        assert!(
            (physical[i].mass - direct.mass).abs() <= 1e-15 * direct.mass,
            "link {}",
            i + 1
        );
        assert!(
            (physical[i].inertia - direct.inertia).abs() <= 1e-14 * direct.inertia,
            "link {}: {} vs {}",
            i + 1,
            physical[i].inertia,
            direct.inertia
        );
        assert_eq!(hinged[i].mass, physical[i].mass);
        let last = i == 3;
        assert_eq!(
            hinged[i].inertia,
            if last { spec.payload.inertia } else { 0.0 }
        );
    }
    // Table I three times, no payload (MODEL.md's table): 2.2 kg and 0.356667 kg m² on
    // link 1 (hub 2, link 2, hub 3, motor 3 at 0.5 m, link 3 from 0.5 m to 1 m), 1.1 kg and
    // 0.028333 kg m² on link 2.
    let three = Spec::from_toml_str(THREE_LINKS)
        .unwrap()
        .tip_loads()
        .unwrap();
    let link1 = 0.02 + 0.1 * 0.25 / 3.0 + 0.02 + 1.0 * 0.25 + 0.1 * (1.0 - 0.125) / 1.5;
    assert!((three[0].mass - 2.2).abs() < 1e-14 && (three[0].inertia - link1).abs() < 1e-14);
    assert!(
        (three[1].mass - 1.1).abs() < 1e-14
            && (three[1].inertia - 0.028_333_333_333_333_33).abs() < 1e-14
    );
    assert_eq!((three[2].mass, three[2].inertia), (0.0, 0.0));
}

#[test]
fn one_link_carries_the_payload_under_either_preset() {
    let mut spec = Spec::from_toml_str(ONE_LINK)
        .unwrap()
        .with_payload_mass(0.1)
        .unwrap();
    spec.payload.inertia = 4e-4;
    for preset in [TipLoadPreset::Physical, TipLoadPreset::Hinged] {
        assert_eq!(
            spec.with_tip_loads(preset).tip_loads().unwrap(),
            [TipLoad {
                mass: 0.1,
                inertia: 4e-4
            }]
        );
    }
}

#[test]
fn a_chain_s_modal_model_has_every_link_s_modes_normalised_with_its_tip_load() {
    let spec = Spec::from_toml_str(THREE_LINKS)
        .unwrap()
        .with_payload_mass(0.05)
        .unwrap();
    let model = ModalModel::new(&spec).unwrap();
    let tips = spec.tip_loads().unwrap();
    assert_eq!(model.link_count(), 3);
    let rule = model_spec::GaussLegendre::modal();
    for (index, link) in model.links.iter().enumerate() {
        assert_eq!(link.tip, tips[index]);
        assert_eq!(model.constants[index].phi_tip.len(), 2);
        for j in 0..2 {
            for k in 0..2 {
                let mass = link.generalised_mass(j, k, &rule);
                let expected = if j == k { link.link.mass() } else { 0.0 };
                assert!(
                    (mass - expected).abs() < 1e-10,
                    "link {} ({j}, {k}): {mass}",
                    index + 1
                );
            }
        }
    }
    // Link 1's tip carries the most: its first clamped–mass frequency is the lowest.
    let first: Vec<f64> = model.links.iter().map(|link| link.modes[0].omega).collect();
    assert!(first[0] < first[1] && first[1] < first[2], "{first:?}");
}
