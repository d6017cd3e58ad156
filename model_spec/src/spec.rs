//! Model specification files: the physical parameters of the arm (links, hubs, payload,
//! damping) read from TOML into typed structs, validated field by field, and the tip loads
//! `M_Ei`, `I_Ei` of each link's clamped–mass mode shapes by preset (MODEL.md "Tip loads"),
//! and the gravitational acceleration of an arm in a vertical plane (MODEL.md "Gravity").

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The largest number of assumed modes per link the crate supports.
pub const MAX_MODES_PER_LINK: usize = 6;

/// The largest number of links a spec may have.
pub const MAX_LINKS: usize = 4;

/// Number of modes per link when a spec file does not say (the paper's case).
pub const DEFAULT_MODES_PER_LINK: usize = 2;

/// Damping factor when a spec file has no `[damping]` table: `d_ij = 0.1 √K_ij` (paper).
pub const DEFAULT_SQRT_STIFFNESS_FACTOR: f64 = 0.1;

/// The embedded Table I spec (`model_spec/specs/paper.toml`).
pub const PAPER_SPEC_TOML: &str = include_str!("../specs/paper.toml");

/// Which effective tip loads the mode shapes of each link use (MODEL.md "Tip loads").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TipLoadPreset {
    /// De Luca & Siciliano's choice (default): link 1 carries motor 2, all of link 2 and the
    /// payload; link 2 carries the payload.
    #[default]
    Physical,
    /// Eqs. 24–25 of the paper literally: no `M_h2` on link 1, and `M_p l_2²` in `I_E2`.
    AsPrinted,
    /// For an arm whose joints turn freely: link 1's tip carries the translating mass
    /// `M_h2 + m_2 + M_p` but no rotary inertia (a free joint transmits no moment, so
    /// neither `J_h2` nor link 2 nor the payload resists the slope of link 1's tip); link 2
    /// as in `physical`.
    Hinged,
}

impl TipLoadPreset {
    /// Every preset, in the order the reports list them.
    pub const ALL: [TipLoadPreset; 3] = [
        TipLoadPreset::Physical,
        TipLoadPreset::AsPrinted,
        TipLoadPreset::Hinged,
    ];

    /// The name used in spec files: `"physical"`, `"as_printed"` or `"hinged"`.
    pub fn as_str(self) -> &'static str {
        match self {
            TipLoadPreset::Physical => "physical",
            TipLoadPreset::AsPrinted => "as_printed",
            TipLoadPreset::Hinged => "hinged",
        }
    }

    /// Parses a spec-file name; the error names the field `tip_loads`.
    pub fn from_name(name: &str) -> Result<TipLoadPreset, SpecError> {
        match name {
            "physical" => Ok(TipLoadPreset::Physical),
            "as_printed" => Ok(TipLoadPreset::AsPrinted),
            "hinged" => Ok(TipLoadPreset::Hinged),
            other => Err(SpecError::invalid(
                "tip_loads",
                "unknown preset; must be \"physical\", \"as_printed\" or \"hinged\"",
                format!("{other:?}"),
            )),
        }
    }
}

impl std::fmt::Display for TipLoadPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One uniform Euler–Bernoulli link.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Linear mass density `ρ_i`, kg/m (> 0).
    pub rho: f64,
    /// Flexural rigidity `EI_i`, N m² (> 0).
    pub ei: f64,
    /// Length `l_i`, m (> 0).
    pub length: f64,
}

impl LinkSpec {
    /// Link mass `m_i = ρ_i l_i`, kg.
    pub fn mass(&self) -> f64 {
        self.rho * self.length
    }
}

/// The motors and hubs of the joints, joint 1 (the base) to joint `n` (link `n`'s base).
///
/// It serialises as the `[hub]` table of the spec file: `inertia`, `gear_ratio` and, for two
/// links, `motor2_mass` (the paper's key), for any other number of links `motor_mass`.
#[derive(Clone, Debug, PartialEq)]
pub struct HubSpec {
    /// Hub inertias `[J_h1, …, J_hn]` seen at the joints, one per link, kg m² (≥ 0).
    pub inertia: Vec<f64>,
    /// Gear ratios `[G_1, …, G_n]` from motor torque to joint torque, one per link,
    /// dimensionless (> 0); all 1 when omitted.
    pub gear_ratio: Vec<f64>,
    /// Masses `[M_h2, …, M_hn]` of the motors at joints 2 to `n`, one per link but the
    /// first, kg (≥ 0): empty for one link, `[M_h2]` (the file's `motor2_mass`) for two.
    pub motor_mass: Vec<f64>,
}

impl HubSpec {
    /// `M_h2`, the mass of the motor at joint 2 (the paper's `motor2_mass`); `None` for one
    /// link.
    pub fn motor2_mass(&self) -> Option<f64> {
        self.motor_mass.first().copied()
    }

    /// Whether the table is written with the two-link key `motor2_mass`.
    fn two_links(&self) -> bool {
        self.inertia.len() == 2 && self.motor_mass.len() == 1
    }
}

impl Serialize for HubSpec {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut table = serializer.serialize_struct("HubSpec", 3)?;
        table.serialize_field("inertia", &self.inertia)?;
        table.serialize_field("gear_ratio", &self.gear_ratio)?;
        if self.two_links() {
            table.serialize_field("motor2_mass", &self.motor_mass[0])?;
        } else {
            table.serialize_field("motor_mass", &self.motor_mass)?;
        }
        table.end()
    }
}

/// The `[hub]` table as written: `motor2_mass` (two links) and `motor_mass` both optional,
/// so that [`HubFile::hub`] can say which one is missing or that both are given.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HubFile {
    inertia: Vec<f64>,
    gear_ratio: Option<Vec<f64>>,
    motor_mass: Option<Vec<f64>>,
    motor2_mass: Option<f64>,
}

impl HubFile {
    /// The hubs of an arm of `links` links: every list checked for its length, the motor
    /// masses for their values under the key they were written with.
    fn hub(self, links: usize) -> Result<HubSpec, SpecError> {
        check_count("hub.inertia", self.inertia.len(), links, links)?;
        let gear_ratio = match self.gear_ratio {
            Some(ratios) => {
                check_count("hub.gear_ratio", ratios.len(), links, links)?;
                ratios
            }
            None => vec![1.0; links],
        };
        let motors = links - 1;
        let motor_mass = match (self.motor2_mass, self.motor_mass) {
            (Some(m2), Some(list)) => {
                return Err(SpecError::invalid(
                    "hub",
                    "give `motor_mass` or, for two links, `motor2_mass`, not both",
                    format!("motor2_mass = {m2} and motor_mass = {list:?}"),
                ))
            }
            (Some(m2), None) if links == 2 => {
                check_non_negative("hub.motor2_mass", m2)?;
                vec![m2]
            }
            (Some(m2), None) => {
                return Err(SpecError::invalid(
                    "hub.motor2_mass",
                    format!(
                        "is the key of a two-link arm; for {} give `hub.motor_mass`, {}",
                        plural(links, "link", "links"),
                        motor_list_text(links)
                    ),
                    format!("motor2_mass = {m2}"),
                ))
            }
            (None, Some(list)) => {
                check_count("hub.motor_mass", list.len(), links, motors)?;
                for (index, &mass) in list.iter().enumerate() {
                    check_non_negative(&format!("hub.motor_mass[{}]", index + 1), mass)?;
                }
                list
            }
            (None, None) if links == 1 => Vec::new(),
            (None, None) if links == 2 => {
                return Err(SpecError::Missing {
                    field: "hub.motor2_mass".to_string(),
                    what: "the mass of the motor at joint 2, kg (or `motor_mass = [M_h2]`)"
                        .to_string(),
                })
            }
            (None, None) => {
                return Err(SpecError::Missing {
                    field: "hub.motor_mass".to_string(),
                    what: format!(
                        "{} for {}",
                        motor_list_text(links),
                        plural(links, "link", "links")
                    ),
                })
            }
        };
        Ok(HubSpec {
            inertia: self.inertia,
            gear_ratio,
            motor_mass,
        })
    }
}

/// `[M_h2, …, M_hn]` with its entry count, for the messages about `hub.motor_mass`.
fn motor_list_text(links: usize) -> String {
    let names: Vec<String> = (2..=links).map(|joint| format!("M_h{joint}")).collect();
    format!(
        "[{}] ({}, the motors at joints 2 to {links})",
        names.join(", "),
        plural(links - 1, "entry", "entries")
    )
}

/// `1 link`, `3 links`.
fn plural(count: usize, one: &str, many: &str) -> String {
    if count == 1 {
        format!("{count} {one}")
    } else {
        format!("{count} {many}")
    }
}

/// Checks that a list with one entry per link (or per motor) has `expected` entries.
fn check_count(field: &str, found: usize, links: usize, expected: usize) -> Result<(), SpecError> {
    if found == expected {
        Ok(())
    } else {
        Err(SpecError::Count {
            field: field.to_string(),
            found,
            links,
            expected,
        })
    }
}

/// The payload at link 2's tip (a point mass with rotary inertia).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Payload mass `M_p`, kg (≥ 0); 0 when omitted.
    #[serde(default)]
    pub mass: f64,
    /// Payload rotary inertia about its centre `J_p`, kg m² (≥ 0); 0 when omitted (the
    /// paper does not give it).
    #[serde(default)]
    pub inertia: f64,
}

/// Gravity in the plane of motion (MODEL.md "Gravity"): the optional `[gravity]` table. The
/// default, `acceleration = 0`, is the paper's horizontal arm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravitySpec {
    /// Magnitude `g` of the gravitational acceleration, m/s² (finite, ≥ 0); 0 when omitted.
    #[serde(default)]
    pub acceleration: f64,
    /// The direction in which gravity pulls, in the base frame (θ1 = 0 points along its x
    /// axis): finite and nonzero, `[0, -1]` when omitted. It need not be a unit vector: the
    /// model uses `direction / |direction|` ([`GravitySpec::vector`]), so `[0, -2]` means the
    /// same as `[0, -1]`.
    #[serde(default = "default_gravity_direction")]
    pub direction: [f64; 2],
}

fn default_gravity_direction() -> [f64; 2] {
    [0.0, -1.0]
}

impl Default for GravitySpec {
    fn default() -> GravitySpec {
        GravitySpec {
            acceleration: 0.0,
            direction: default_gravity_direction(),
        }
    }
}

impl GravitySpec {
    /// The gravitational acceleration vector `g⃗ = g d / |d|` in the base frame, m/s² (the
    /// runtime inputs `gx`, `gy` of the closed form).
    pub fn vector(&self) -> [f64; 2] {
        let length = self.direction[0].hypot(self.direction[1]);
        [
            self.acceleration * self.direction[0] / length,
            self.acceleration * self.direction[1] / length,
        ]
    }

    /// The rules of the table: `acceleration` finite and ≥ 0, `direction` finite and nonzero.
    fn validate(&self) -> Result<(), SpecError> {
        check_non_negative("gravity.acceleration", self.acceleration)?;
        for (index, &component) in self.direction.iter().enumerate() {
            check_finite(&format!("gravity.direction[{}]", index + 1), component)?;
        }
        if self.direction == [0.0, 0.0] {
            return Err(SpecError::invalid(
                "gravity.direction",
                "must be nonzero",
                format!("[{}, {}]", self.direction[0], self.direction[1]),
            ));
        }
        Ok(())
    }
}

/// Structural damping law of the modes (MODEL.md "Damping"): exactly one of the three keys of
/// the `[damping]` table. It serialises as that table, `{"sqrt_stiffness_factor": c}`,
/// `{"ratio": ζ}` or `{"kelvin_voigt": β}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingSpec {
    /// `c` in `d_ij = c √K_i,jj`, √(kg) (N s/m per √(N/m)), ≥ 0; the paper uses 0.1.
    SqrtStiffnessFactor(f64),
    /// The modal damping ratio `ζ` of every assumed mode, dimensionless, ≥ 0:
    /// `d_ij = 2 ζ ω_ij m_i`, the damping of the uncoupled mode `m_i q̈ + d q̇ + ω² m_i q`.
    Ratio(f64),
    /// Kelvin–Voigt (stiffness-proportional) damping `D = β K` on the modal block, `β` in s,
    /// ≥ 0: the material's stress `EI (v'' + β v̇'')`. `K_i` is diagonal (to round-off, for
    /// every tip-load preset: the modes are orthogonal in the inner product that includes the
    /// tip loads), so `D = β K` is `d_ij = β K_i,jj`, the ratio `ζ_ij = β ω_ij / 2`.
    KelvinVoigt(f64),
}

impl Default for DampingSpec {
    fn default() -> DampingSpec {
        DampingSpec::SqrtStiffnessFactor(DEFAULT_SQRT_STIFFNESS_FACTOR)
    }
}

impl DampingSpec {
    /// The modal damping `d_ij`, N s/m, of a mode with natural frequency `omega` (rad/s) and
    /// stiffness `K_i,jj = stiffness` (N/m) on a link whose modes are normalised to the modal
    /// mass `modal_mass = m_i` (kg, MODEL.md "Normalisation").
    pub fn modal_damping(self, omega: f64, stiffness: f64, modal_mass: f64) -> f64 {
        match self {
            DampingSpec::SqrtStiffnessFactor(factor) => factor * stiffness.sqrt(),
            DampingSpec::Ratio(ratio) => 2.0 * ratio * omega * modal_mass,
            DampingSpec::KelvinVoigt(beta) => beta * stiffness,
        }
    }

    /// The dotted field name of the key in the spec file.
    pub fn field(self) -> &'static str {
        match self {
            DampingSpec::SqrtStiffnessFactor(_) => "damping.sqrt_stiffness_factor",
            DampingSpec::Ratio(_) => "damping.ratio",
            DampingSpec::KelvinVoigt(_) => "damping.kelvin_voigt",
        }
    }

    /// The value of the key.
    pub fn value(self) -> f64 {
        match self {
            DampingSpec::SqrtStiffnessFactor(value)
            | DampingSpec::Ratio(value)
            | DampingSpec::KelvinVoigt(value) => value,
        }
    }
}

/// The `[damping]` table as written: every key optional, so that giving more than one or none
/// is reported by [`DampingFile::law`] with a message naming them all.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DampingFile {
    sqrt_stiffness_factor: Option<f64>,
    ratio: Option<f64>,
    kelvin_voigt: Option<f64>,
}

impl DampingFile {
    /// The rule that every error of the table states.
    const RULE: &'static str =
        "give exactly one of `sqrt_stiffness_factor`, `ratio` and `kelvin_voigt`";

    /// The one damping law the table gives.
    fn law(&self) -> Result<DampingSpec, SpecError> {
        let given: Vec<DampingSpec> = [
            self.sqrt_stiffness_factor
                .map(DampingSpec::SqrtStiffnessFactor),
            self.ratio.map(DampingSpec::Ratio),
            self.kelvin_voigt.map(DampingSpec::KelvinVoigt),
        ]
        .into_iter()
        .flatten()
        .collect();
        match given.as_slice() {
            [law] => Ok(*law),
            [] => Err(SpecError::invalid(
                "damping",
                Self::RULE,
                "neither".to_string(),
            )),
            several => {
                let keys: Vec<String> = several
                    .iter()
                    .map(|law| {
                        format!(
                            "{} = {}",
                            law.field().trim_start_matches("damping."),
                            law.value()
                        )
                    })
                    .collect();
                let count = if several.len() == 2 {
                    "both"
                } else {
                    "all three"
                };
                Err(SpecError::invalid(
                    "damping",
                    Self::RULE,
                    format!("{count} ({})", keys.join(", ")),
                ))
            }
        }
    }
}

/// The number of assumed modes of each link: one count for every link (`modes_per_link = 2`)
/// or a list with one count per link, base to tip (`modes_per_link = [3, 2, 2]`). A list
/// whose counts are all equal is read as the one count, so it serialises as a number, as a
/// two-link spec always has.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(untagged)]
pub enum ModesPerLink {
    /// The same count for every link.
    Every(usize),
    /// One count per link, base to tip.
    PerLink(Vec<usize>),
}

impl ModesPerLink {
    /// The count every link has, if they all have the same.
    pub fn uniform(&self) -> Option<usize> {
        match self {
            ModesPerLink::Every(n) => Some(*n),
            ModesPerLink::PerLink(counts) => match counts.split_first() {
                Some((&first, rest)) if rest.iter().all(|&n| n == first) => Some(first),
                _ => None,
            },
        }
    }

    /// The count of link `link` (0-based); for a list, `None` past its end.
    pub fn of_link(&self, link: usize) -> Option<usize> {
        match self {
            ModesPerLink::Every(n) => Some(*n),
            ModesPerLink::PerLink(counts) => counts.get(link).copied(),
        }
    }

    /// A list with all counts equal becomes the one count.
    fn normalised(self) -> ModesPerLink {
        match self.uniform() {
            Some(n) => ModesPerLink::Every(n),
            None => self,
        }
    }

    /// The rule: every count in `1..=MAX_MODES_PER_LINK`, a list with one count per link.
    fn validate(&self, links: usize) -> Result<(), SpecError> {
        let check = |field: String, n: usize| {
            if (1..=MAX_MODES_PER_LINK).contains(&n) {
                Ok(())
            } else {
                Err(SpecError::invalid(
                    field,
                    format!("must be in 1..={MAX_MODES_PER_LINK}"),
                    n.to_string(),
                ))
            }
        };
        match self {
            ModesPerLink::Every(n) => check("modes_per_link".to_string(), *n),
            ModesPerLink::PerLink(counts) => {
                check_count("modes_per_link", counts.len(), links, links)?;
                for (index, &n) in counts.iter().enumerate() {
                    check(format!("modes_per_link[{}]", index + 1), n)?;
                }
                Ok(())
            }
        }
    }
}

impl From<usize> for ModesPerLink {
    fn from(n: usize) -> ModesPerLink {
        ModesPerLink::Every(n)
    }
}

/// `2` for one count, `[3, 2, 2]` for a list: as the spec file writes it.
impl std::fmt::Display for ModesPerLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModesPerLink::Every(n) => write!(f, "{n}"),
            ModesPerLink::PerLink(counts) => {
                let words: Vec<String> = counts.iter().map(usize::to_string).collect();
                write!(f, "[{}]", words.join(", "))
            }
        }
    }
}

/// `modes_per_link` as written: a whole number or a list of them, kept as written so that
/// the range check quotes the value ([`ModesFile::counts`]).
enum ModesFile {
    Every(i64),
    PerLink(Vec<i64>),
}

impl<'de> Deserialize<'de> for ModesFile {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<ModesFile, D::Error> {
        struct Counts;
        impl<'de> serde::de::Visitor<'de> for Counts {
            type Value = ModesFile;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a whole number of modes, or a list with one per link")
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> Result<ModesFile, E> {
                Ok(ModesFile::Every(n))
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> Result<ModesFile, E> {
                Ok(ModesFile::Every(i64::try_from(n).unwrap_or(i64::MAX)))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<ModesFile, A::Error> {
                let mut counts = Vec::new();
                while let Some(n) = seq.next_element::<i64>()? {
                    counts.push(n);
                }
                Ok(ModesFile::PerLink(counts))
            }
        }
        deserializer.deserialize_any(Counts)
    }
}

impl ModesFile {
    /// The counts of an arm of `links` links: each in `1..=MAX_MODES_PER_LINK`, a list with
    /// one per link; a list of equal counts becomes the one count.
    fn counts(&self, links: usize) -> Result<ModesPerLink, SpecError> {
        let check = |field: String, n: i64| match usize::try_from(n) {
            Ok(n) if (1..=MAX_MODES_PER_LINK).contains(&n) => Ok(n),
            _ => Err(SpecError::invalid(
                field,
                format!("must be in 1..={MAX_MODES_PER_LINK}"),
                n.to_string(),
            )),
        };
        match self {
            ModesFile::Every(n) => Ok(ModesPerLink::Every(check(
                "modes_per_link".to_string(),
                *n,
            )?)),
            ModesFile::PerLink(counts) => {
                check_count("modes_per_link", counts.len(), links, links)?;
                let counts = counts
                    .iter()
                    .enumerate()
                    .map(|(index, &n)| check(format!("modes_per_link[{}]", index + 1), n))
                    .collect::<Result<Vec<usize>, SpecError>>()?;
                Ok(ModesPerLink::PerLink(counts).normalised())
            }
        }
    }
}

/// Constant effective load at a link's tip used by its clamped–mass mode shapes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
pub struct TipLoad {
    /// Tip mass `M_Ei`, kg.
    pub mass: f64,
    /// Tip rotary inertia `I_Ei`, kg m².
    pub inertia: f64,
}

/// A complete, validated model specification.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spec {
    /// Human-readable name of the configuration.
    pub name: String,
    /// Number of assumed modes of each link, `1..=6`: one count or one per link.
    pub modes_per_link: ModesPerLink,
    /// Which tip loads the mode shapes use.
    pub tip_loads: TipLoadPreset,
    /// The links, base (index 0, "link 1") to tip (index `n − 1`, "link n"), 1 to
    /// [`MAX_LINKS`] of them.
    pub links: Vec<LinkSpec>,
    /// Motors and hubs, one entry per joint.
    pub hub: HubSpec,
    /// Payload at the last link's tip.
    pub payload: PayloadSpec,
    /// Structural damping law.
    pub damping: DampingSpec,
    /// Gravity in the plane of motion (none by default).
    pub gravity: GravitySpec,
    /// Whether the model is foreshortened (MODEL.md "Foreshortening": an inextensible link
    /// shortens as it bends, `E_1` turns by the tip slope to second order, and the strain
    /// energy has the curvature of the bent link to fourth order); `false`, the paper's
    /// model, by default.
    pub foreshortening: bool,
}

/// Everything that can be wrong with a spec or experiment file.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("cannot read `{}`: {source}", path.display())]
    Io {
        /// The path as given.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML or does not fit the schema (unknown key, missing field,
    /// wrong type); `message` is toml's, with line and column.
    #[error("{message}")]
    Parse {
        /// toml's message, including `line N, column M` and the offending line.
        message: String,
    },
    /// A field has a value outside its rule, e.g. `link[2].length: must be > 0, got -0.5`.
    #[error("{field}: {rule}, got {got}")]
    Invalid {
        /// Dotted path of the field; array entries and links are numbered from 1.
        field: String,
        /// The rule the value breaks.
        rule: String,
        /// The offending value as written.
        got: String,
    },
    /// The CSV file of a `samples` torque (`torque.path`) cannot be read or breaks a rule.
    #[error("torque.path `{}`: {source}", path.display())]
    TorqueSamples {
        /// The CSV file, as resolved (relative to the experiment file).
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: crate::torque::TorqueError,
    },
    /// A list with one entry per link (or per motor) has another length, e.g.
    /// `hub.inertia: 2 entries for 3 links; expected 3`.
    #[error(
        "{field}: {} for {}; expected {expected}",
        plural(*.found, "entry", "entries"),
        plural(*.links, "link", "links")
    )]
    Count {
        /// Dotted path of the list.
        field: String,
        /// Its number of entries.
        found: usize,
        /// The spec's number of links.
        links: usize,
        /// The number of entries it must have.
        expected: usize,
    },
    /// A field the spec needs is not given (for this number of links).
    #[error("{field}: missing; give {what}")]
    Missing {
        /// Dotted path of the field.
        field: String,
        /// What it holds.
        what: String,
    },
    /// An error inside a named file.
    #[error("{}: {source}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        #[source]
        source: Box<SpecError>,
    },
}

impl SpecError {
    /// A field-rule violation.
    pub fn invalid(
        field: impl Into<String>,
        rule: impl Into<String>,
        got: impl Into<String>,
    ) -> SpecError {
        SpecError::Invalid {
            field: field.into(),
            rule: rule.into(),
            got: got.into(),
        }
    }

    /// The offending field, for [`SpecError::Invalid`] (also inside [`SpecError::InFile`]).
    pub fn field(&self) -> Option<&str> {
        match self {
            SpecError::Invalid { field, .. }
            | SpecError::Count { field, .. }
            | SpecError::Missing { field, .. } => Some(field),
            SpecError::TorqueSamples { .. } => Some("torque.path"),
            SpecError::InFile { source, .. } => source.field(),
            _ => None,
        }
    }

    /// Attaches the file name to an error found in its contents.
    pub(crate) fn in_file(self, path: &Path) -> SpecError {
        SpecError::InFile {
            path: path.to_path_buf(),
            source: Box::new(self),
        }
    }

    pub(crate) fn parse(error: toml::de::Error) -> SpecError {
        SpecError::Parse {
            message: error.to_string().trim_end().to_string(),
        }
    }
}

/// Checks `value` is a finite number; the first rule of every real field.
pub(crate) fn check_finite(field: &str, value: f64) -> Result<(), SpecError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SpecError::invalid(
            field,
            "must be a finite number",
            format!("{value}"),
        ))
    }
}

/// Checks `value` is finite and `> 0`.
pub(crate) fn check_positive(field: &str, value: f64) -> Result<(), SpecError> {
    check_finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(SpecError::invalid(field, "must be > 0", format!("{value}")))
    }
}

/// Checks `value` is finite and `≥ 0`.
pub(crate) fn check_non_negative(field: &str, value: f64) -> Result<(), SpecError> {
    check_finite(field, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(SpecError::invalid(
            field,
            "must be >= 0",
            format!("{value}"),
        ))
    }
}

/// The spec file as written, before the checks that serde cannot express.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    name: String,
    modes_per_link: Option<ModesFile>,
    #[serde(default = "default_tip_loads")]
    tip_loads: String,
    link: Vec<LinkSpec>,
    hub: HubFile,
    #[serde(default)]
    payload: PayloadSpec,
    damping: Option<DampingFile>,
    #[serde(default)]
    gravity: GravitySpec,
    #[serde(default)]
    foreshortening: bool,
}

fn default_tip_loads() -> String {
    TipLoadPreset::Physical.as_str().to_string()
}

/// Checks that an arm has 1 to [`MAX_LINKS`] links.
fn check_link_count(links: usize) -> Result<(), SpecError> {
    if (1..=MAX_LINKS).contains(&links) {
        Ok(())
    } else {
        Err(SpecError::invalid(
            "link",
            format!("must be 1 to {MAX_LINKS} [[link]] tables (base to tip)"),
            format!("{links} tables"),
        ))
    }
}

/// A float as a TOML literal that reads back to the same value.
fn toml_float(value: f64) -> String {
    if value.is_nan() {
        "nan".to_string()
    } else if value.is_infinite() {
        if value > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        format!("{value:?}")
    }
}

impl Spec {
    /// Parses and validates a spec from TOML text. Parse errors keep toml's line/column
    /// message; rule violations name the field (`link[2].length: must be > 0, got -0.5`).
    pub fn from_toml_str(text: &str) -> Result<Spec, SpecError> {
        let file: SpecFile = toml::from_str(text).map_err(SpecError::parse)?;
        let links = file.link;
        check_link_count(links.len())?;
        let modes_per_link = match &file.modes_per_link {
            Some(counts) => counts.counts(links.len())?,
            None => ModesPerLink::Every(DEFAULT_MODES_PER_LINK),
        };
        let tip_loads = TipLoadPreset::from_name(&file.tip_loads)?;
        let hub = file.hub.hub(links.len())?;
        let damping = match &file.damping {
            Some(table) => table.law()?,
            None => DampingSpec::default(),
        };
        let spec = Spec {
            name: file.name,
            modes_per_link,
            tip_loads,
            links,
            hub,
            payload: file.payload,
            damping,
            gravity: file.gravity,
            foreshortening: file.foreshortening,
        };
        spec.validate()?;
        Ok(spec)
    }

    /// Reads, parses and validates a spec file; every error names the path.
    pub fn from_path(path: &Path) -> Result<Spec, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Spec::from_toml_str(&text).map_err(|e| e.in_file(path))
    }

    /// Table I of the paper with no payload (the embedded `specs/paper.toml`).
    pub fn paper() -> Spec {
        // The embedded file is checked by the test `embedded_paper_spec_is_table_one`.
        Spec::from_toml_str(PAPER_SPEC_TOML).expect("the embedded specs/paper.toml is a valid spec")
    }

    /// Checks every field against its rule; the error names the first offending field.
    pub fn validate(&self) -> Result<(), SpecError> {
        let links = self.links.len();
        check_link_count(links)?;
        self.modes_per_link.validate(links)?;
        if self.tip_loads == TipLoadPreset::AsPrinted && links != 2 {
            return Err(SpecError::invalid(
                "tip_loads",
                "\"as_printed\" is eqs. 24-25 of the two-link paper; \
                 for another number of links use \"physical\" or \"hinged\"",
                format!("\"as_printed\" with {}", plural(links, "link", "links")),
            ));
        }
        check_count("hub.inertia", self.hub.inertia.len(), links, links)?;
        check_count("hub.gear_ratio", self.hub.gear_ratio.len(), links, links)?;
        let motor_field = if links == 2 {
            "hub.motor2_mass"
        } else {
            "hub.motor_mass"
        };
        check_count(motor_field, self.hub.motor_mass.len(), links, links - 1)?;
        for (index, link) in self.links.iter().enumerate() {
            let number = index + 1;
            check_positive(&format!("link[{number}].rho"), link.rho)?;
            check_positive(&format!("link[{number}].ei"), link.ei)?;
            check_positive(&format!("link[{number}].length"), link.length)?;
        }
        for joint in 0..links {
            let number = joint + 1;
            check_non_negative(&format!("hub.inertia[{number}]"), self.hub.inertia[joint])?;
            check_positive(
                &format!("hub.gear_ratio[{number}]"),
                self.hub.gear_ratio[joint],
            )?;
        }
        for (index, &mass) in self.hub.motor_mass.iter().enumerate() {
            if links == 2 {
                check_non_negative("hub.motor2_mass", mass)?;
            } else {
                check_non_negative(&format!("hub.motor_mass[{}]", index + 1), mass)?;
            }
        }
        check_non_negative("payload.mass", self.payload.mass)?;
        check_non_negative("payload.inertia", self.payload.inertia)?;
        check_non_negative(self.damping.field(), self.damping.value())?;
        self.gravity.validate()?;
        Ok(())
    }

    /// The same spec with payload mass `M_p = kg`, validated.
    pub fn with_payload_mass(&self, kg: f64) -> Result<Spec, SpecError> {
        let mut spec = self.clone();
        spec.payload.mass = kg;
        spec.validate()?;
        Ok(spec)
    }

    /// The same spec with `n` modes per link, validated.
    pub fn with_modes_per_link(&self, n: usize) -> Result<Spec, SpecError> {
        let mut spec = self.clone();
        spec.modes_per_link = ModesPerLink::Every(n);
        spec.validate()?;
        Ok(spec)
    }

    /// The same spec with another damping law, validated.
    pub fn with_damping(&self, damping: DampingSpec) -> Result<Spec, SpecError> {
        let mut spec = self.clone();
        spec.damping = damping;
        spec.validate()?;
        Ok(spec)
    }

    /// The same spec with gravity `gravity`, validated.
    pub fn with_gravity(&self, gravity: GravitySpec) -> Result<Spec, SpecError> {
        let mut spec = self.clone();
        spec.gravity = gravity;
        spec.validate()?;
        Ok(spec)
    }

    /// The same spec with the foreshortened kinematics (`true`) or the paper's (`false`).
    pub fn with_foreshortening(&self, foreshortening: bool) -> Spec {
        let mut spec = self.clone();
        spec.foreshortening = foreshortening;
        spec
    }

    /// The same spec with another tip-load preset.
    pub fn with_tip_loads(&self, preset: TipLoadPreset) -> Spec {
        let mut spec = self.clone();
        spec.tip_loads = preset;
        spec
    }

    /// The constant tip loads `(M_Ei, I_Ei)` of the mode shapes of every link, base to tip
    /// (MODEL.md "Tip loads" and "Chains of one to four links"). `B_i` is everything beyond
    /// link `i`'s tip seen as one rigid body welded to it, the outboard links laid straight:
    /// its mass `M`, first moment `S` and inertia `I` about link `i`'s tip. `B_n` is the
    /// payload `(M_p, 0, J_p)`; for `i < n`, with link `i+1`'s mass `m` and length `l`,
    /// `M_i = M_h,i+1 + m + M_i+1`, `S_i = m l/2 + S_i+1 + M_i+1 l` and
    /// `I_i = J_h,i+1 + m l²/3 + I_i+1 + 2 l S_i+1 + M_i+1 l²` (the body beyond moved to
    /// link `i+1`'s base: `∫(s + l)² dm`):
    /// - `physical`: link `i` carries `B_i`; for two links `M_E1 = M_h2 + m_2 + M_p`,
    ///   `I_E1 = J_h2 + m_2 l_2²/3 + J_p + M_p l_2²`, `M_E2 = M_p`, `I_E2 = J_p`;
    /// - `hinged`: every link but the last carries `B_i`'s mass and no rotary inertia, the
    ///   last one the payload;
    /// - `as_printed` (two links only, eqs. 24–25): `M_E1 = m_2 + M_p`, `I_E1 = m_2 l_2²/3 +
    ///   J_h2 + J_p + M_p l_2²`, `M_E2 = M_p`, `I_E2 = J_p + M_p l_2²`.
    ///
    /// `m l²/3` is a uniform link's inertia about its base; the configuration-dependent
    /// `M_DE` terms are left out, as eq. 23 does.
    ///
    /// # Errors
    /// The [`Spec::validate`] error of a spec whose hub lists do not have one entry per
    /// link or motor, or of `as_printed` with other than two links.
    pub fn tip_loads(&self) -> Result<Vec<TipLoad>, SpecError> {
        let links = self.links.len();
        let lists_fit =
            links >= 1 && self.hub.inertia.len() == links && self.hub.motor_mass.len() == links - 1;
        if !lists_fit || (self.tip_loads == TipLoadPreset::AsPrinted && links != 2) {
            self.validate()?;
        }
        let payload = &self.payload;
        let payload_body = TipLoad {
            mass: payload.mass,
            inertia: payload.inertia,
        };
        if self.tip_loads == TipLoadPreset::AsPrinted {
            let link2 = &self.links[1];
            let m2 = link2.mass();
            let l2_squared = link2.length * link2.length;
            let payload_inertia_at_joint2 = payload.inertia + payload.mass * l2_squared;
            return Ok(vec![
                TipLoad {
                    mass: m2 + payload.mass,
                    inertia: m2 * l2_squared / 3.0
                        + self.hub.inertia[1]
                        + payload_inertia_at_joint2,
                },
                TipLoad {
                    mass: payload.mass,
                    inertia: payload_inertia_at_joint2,
                },
            ]);
        }
        // B_i from the tip inwards: the body beyond link i's tip is motor and hub i + 1,
        // link i + 1 and the body beyond link i + 1's tip, moved to link i + 1's base.
        // `(mass, first moment, inertia)` about the tip; for two links the first moment of
        // the payload is 0 and the sums are the two-link formulas, term by term.
        let mut bodies = vec![(payload_body.mass, 0.0, payload_body.inertia); links];
        for i in (0..links - 1).rev() {
            let next = &self.links[i + 1];
            let (mass, first_moment, inertia) = bodies[i + 1];
            let m = next.mass();
            let l = next.length;
            let l_squared = l * l;
            let rod_inertia = m * l_squared / 3.0;
            let beyond_inertia_at_joint = inertia + 2.0 * l * first_moment + mass * l_squared;
            bodies[i] = (
                self.hub.motor_mass[i] + m + mass,
                m * l / 2.0 + first_moment + mass * l,
                self.hub.inertia[i + 1] + rod_inertia + beyond_inertia_at_joint,
            );
        }
        let loads = bodies
            .iter()
            .enumerate()
            .map(|(i, &(mass, _, inertia))| TipLoad {
                mass,
                inertia: if self.tip_loads == TipLoadPreset::Hinged && i + 1 < links {
                    0.0
                } else {
                    inertia
                },
            })
            .collect();
        Ok(loads)
    }

    /// The spec as TOML text that [`Spec::from_toml_str`] reads back to an equal spec
    /// (non-finite values are written as TOML's `nan` / `inf`, so an invalid spec's text is
    /// rejected with the same message).
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        // Writing to a String cannot fail.
        let _ = writeln!(out, "name = {:?}", self.name);
        let _ = writeln!(out, "modes_per_link = {}", self.modes_per_link);
        let _ = writeln!(out, "tip_loads = \"{}\"", self.tip_loads.as_str());
        let _ = writeln!(out, "foreshortening = {}", self.foreshortening);
        for link in &self.links {
            let _ = writeln!(out, "\n[[link]]");
            let _ = writeln!(out, "rho = {}", toml_float(link.rho));
            let _ = writeln!(out, "ei = {}", toml_float(link.ei));
            let _ = writeln!(out, "length = {}", toml_float(link.length));
        }
        let list = |values: &[f64]| -> String {
            let words: Vec<String> = values.iter().map(|&v| toml_float(v)).collect();
            format!("[{}]", words.join(", "))
        };
        let _ = writeln!(out, "\n[hub]");
        let _ = writeln!(out, "inertia = {}", list(&self.hub.inertia));
        let _ = writeln!(out, "gear_ratio = {}", list(&self.hub.gear_ratio));
        if self.hub.two_links() {
            let _ = writeln!(out, "motor2_mass = {}", toml_float(self.hub.motor_mass[0]));
        } else {
            let _ = writeln!(out, "motor_mass = {}", list(&self.hub.motor_mass));
        }
        let _ = writeln!(out, "\n[payload]");
        let _ = writeln!(out, "mass = {}", toml_float(self.payload.mass));
        let _ = writeln!(out, "inertia = {}", toml_float(self.payload.inertia));
        let _ = writeln!(out, "\n[damping]");
        let key = self.damping.field().trim_start_matches("damping.");
        let _ = writeln!(out, "{key} = {}", toml_float(self.damping.value()));
        let _ = writeln!(out, "\n[gravity]");
        let _ = writeln!(
            out,
            "acceleration = {}",
            toml_float(self.gravity.acceleration)
        );
        let _ = writeln!(
            out,
            "direction = [{}, {}]",
            toml_float(self.gravity.direction[0]),
            toml_float(self.gravity.direction[1])
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_paper_spec_is_table_one() {
        let spec = Spec::paper();
        for link in &spec.links {
            assert_eq!(
                *link,
                LinkSpec {
                    rho: 0.2,
                    ei: 1.0,
                    length: 0.5
                }
            );
        }
        assert_eq!(spec.hub.inertia, [0.02, 0.02]);
        assert_eq!(spec.hub.gear_ratio, [1.0, 1.0]);
        assert_eq!(spec.hub.motor_mass, [1.0]);
        assert_eq!(spec.hub.motor2_mass(), Some(1.0));
        assert_eq!(
            spec.payload,
            PayloadSpec {
                mass: 0.0,
                inertia: 0.0
            }
        );
        assert_eq!(spec.damping, DampingSpec::SqrtStiffnessFactor(0.1));
        assert_eq!(spec.modes_per_link, ModesPerLink::Every(2));
        assert_eq!(spec.tip_loads, TipLoadPreset::Physical);
        assert_eq!(spec.gravity, GravitySpec::default());
        assert_eq!(spec.gravity.vector(), [0.0, 0.0]);
        assert!(!spec.foreshortening);
    }

    #[test]
    fn physical_tip_loads_of_table_one_with_100_g_payload() {
        let spec = Spec::paper().with_payload_mass(0.1).unwrap();
        let tips = spec.tip_loads().unwrap();
        let (first, second) = (tips[0], tips[1]);
        // M_E1 = 1 + 0.1 + 0.1; I_E1 = 0.02 + 0.1·0.25/3 + 0 + 0.1·0.25.
        assert!((first.mass - 1.2).abs() < 1e-15);
        assert!((first.inertia - (0.02 + 0.025 / 3.0 + 0.025)).abs() < 1e-15);
        assert_eq!(
            second,
            TipLoad {
                mass: 0.1,
                inertia: 0.0
            }
        );
    }

    #[test]
    fn as_printed_tip_loads_of_table_one_with_100_g_payload() {
        let spec = Spec::paper()
            .with_payload_mass(0.1)
            .unwrap()
            .with_tip_loads(TipLoadPreset::AsPrinted);
        let tips = spec.tip_loads().unwrap();
        let (first, second) = (tips[0], tips[1]);
        assert!((first.mass - 0.2).abs() < 1e-15);
        assert!((first.inertia - (0.025 / 3.0 + 0.02 + 0.025)).abs() < 1e-15);
        assert!((second.mass - 0.1).abs() < 1e-15);
        assert!((second.inertia - 0.025).abs() < 1e-15);
    }

    #[test]
    fn hinged_tip_loads_of_table_one_with_100_g_payload_and_inertia() {
        let mut spec = Spec::paper()
            .with_payload_mass(0.1)
            .unwrap()
            .with_tip_loads(TipLoadPreset::Hinged);
        spec.payload.inertia = 3e-4;
        let tips = spec.tip_loads().unwrap();
        let (first, second) = (tips[0], tips[1]);
        // Link 1: M_h2 + m_2 + M_p = 1 + 0.1 + 0.1 translating, no rotary inertia at all.
        assert!((first.mass - 1.2).abs() < 1e-15);
        assert_eq!(first.inertia, 0.0);
        // Link 2 exactly as `physical`.
        let physical = spec
            .with_tip_loads(TipLoadPreset::Physical)
            .tip_loads()
            .unwrap();
        assert_eq!(second, physical[1]);
        assert_eq!(first.mass, physical[0].mass);
    }

    #[test]
    fn every_preset_round_trips_through_its_name() {
        for preset in TipLoadPreset::ALL {
            assert_eq!(TipLoadPreset::from_name(preset.as_str()).unwrap(), preset);
        }
    }

    #[test]
    fn to_toml_round_trips() {
        let spec = Spec::paper()
            .with_payload_mass(0.06)
            .unwrap()
            .with_modes_per_link(5)
            .unwrap()
            .with_tip_loads(TipLoadPreset::AsPrinted)
            .with_gravity(GravitySpec {
                acceleration: 9.81,
                direction: [0.6, -0.8],
            })
            .unwrap()
            .with_foreshortening(true)
            .with_damping(DampingSpec::KelvinVoigt(2e-3))
            .unwrap();
        assert_eq!(Spec::from_toml_str(&spec.to_toml()).unwrap(), spec);
    }
}
