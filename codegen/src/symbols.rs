//! The symbols of the derivation: generalised coordinates and velocities, the joint-angle
//! trigonometric values, and every runtime parameter of the closed form with its meaning.
//!
//! One [`Parameter`] list is the single source of truth for the generated `Params` struct:
//! its field name, its Symbolica symbol, its doc line and the `generated::Constant` it is
//! filled from.

use symbolica::prelude::*;

/// A runtime input of the closed form (a field of the generated `Params`).
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Field name in the generated `Params` struct (also the Symbolica symbol name).
    pub field: String,
    /// Doc line: meaning and units.
    pub doc: String,
    /// Rust expression of the `generated::Constant` that supplies the value.
    pub constant: String,
    /// Symbolica symbol.
    pub symbol: Symbol,
}

/// The structural part of a spec: which optional bodies the derivation includes. An absent
/// body's parameters are exactly zero in the derivation and are not fields of `Params`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Structure {
    /// Hub inertias `J_h1`, `J_h2`.
    pub hub_inertias: bool,
    /// Mass of motor 2, `M_h2`.
    pub motor2_mass: bool,
    /// Payload mass `M_p`.
    pub payload_mass: bool,
    /// Payload inertia `J_p`.
    pub payload_inertia: bool,
}

impl Structure {
    /// Every body present (the committed modules).
    pub const FULL: Structure = Structure {
        hub_inertias: true,
        motor2_mass: true,
        payload_mass: true,
        payload_inertia: true,
    };

    /// The names accepted by `--without`, with the parameter fields each one removes.
    pub const PARTS: [(&'static str, &'static [&'static str]); 4] = [
        ("hub_inertias", &["jh1", "jh2"]),
        ("motor2_mass", &["mh2"]),
        ("payload_mass", &["mp"]),
        ("payload_inertia", &["jp"]),
    ];

    fn present(&self, part: &str) -> bool {
        match part {
            "hub_inertias" => self.hub_inertias,
            "motor2_mass" => self.motor2_mass,
            "payload_mass" => self.payload_mass,
            "payload_inertia" => self.payload_inertia,
            _ => true,
        }
    }

    /// Removes a part by its `--without` name.
    pub fn without(mut self, part: &str) -> Result<Structure, String> {
        match part {
            "hub_inertias" => self.hub_inertias = false,
            "motor2_mass" => self.motor2_mass = false,
            "payload_mass" => self.payload_mass = false,
            "payload_inertia" => self.payload_inertia = false,
            other => {
                let names: Vec<&str> = Self::PARTS.iter().map(|(name, _)| *name).collect();
                return Err(format!(
                    "--without: unknown part `{other}` (one of {})",
                    names.join(", ")
                ));
            }
        }
        Ok(self)
    }

    /// The names of the absent parts, in `PARTS` order.
    pub fn absent(&self) -> Vec<&'static str> {
        Self::PARTS
            .iter()
            .filter(|(name, _)| !self.present(name))
            .map(|(name, _)| *name)
            .collect()
    }

    /// Whether the parameter `field` is left out.
    fn omits(&self, field: &str) -> bool {
        Self::PARTS
            .iter()
            .any(|(name, fields)| !self.present(name) && fields.contains(&field))
    }

    /// Module name: `modesN`, then `_foreshortened` for the foreshortened kinematics, and
    /// `_without_<part>` for each absent part.
    pub fn module_name(&self, n: usize, kinematics: Kinematics) -> String {
        let mut name = format!("modes{n}{}", kinematics.module_suffix());
        for part in self.absent() {
            name.push_str("_without_");
            name.push_str(part);
        }
        name
    }
}

/// Which kinematics the derivation uses (MODEL.md "Coordinates and kinematics" and
/// "Foreshortening").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kinematics {
    /// The paper's: a point of a link keeps its axial coordinate `x`, and the joint-2 frame
    /// turns by the first-order `E_1 = [[1, −s], [s, 1]]`, `s = v_1'(l_1)`.
    Paper,
    /// An inextensible link shortens as it bends: the point at `x` moves along the link by
    /// `u_i(x) = −½ Σ_jk q_ij q_ik Ψ_i,jk(x)`, `Ψ_i,jk(x) = ∫₀ˣ φ_ij' φ_ik' dξ`, and `E_1` is
    /// the rotation by `s` to second order, `[[1 − s²/2, −s], [s, 1 − s²/2]]`.
    Foreshortened,
}

impl Kinematics {
    /// Both, in the order of the committed module set.
    pub const ALL: [Kinematics; 2] = [Kinematics::Paper, Kinematics::Foreshortened];

    /// The name `--kinematics` accepts.
    pub fn name(self) -> &'static str {
        match self {
            Kinematics::Paper => "paper",
            Kinematics::Foreshortened => "foreshortened",
        }
    }

    /// What the module name gains: nothing for the paper's kinematics.
    fn module_suffix(self) -> &'static str {
        match self {
            Kinematics::Paper => "",
            Kinematics::Foreshortened => "_foreshortened",
        }
    }
}

/// All symbols of a model with `n` assumed modes per link.
pub struct Symbols {
    /// Assumed modes per link.
    pub n: usize,
    /// Generalised coordinates `Q = [θ1, θ2, q11…q1n, q21…q2n]` (θ's only for naming:
    /// the angles enter through their cosines and sines).
    pub q: Vec<Symbol>,
    /// Generalised velocities `Q̇`.
    pub qd: Vec<Symbol>,
    /// `cos θ1, sin θ1, cos θ2, sin θ2`.
    pub c1: Symbol,
    pub s1: Symbol,
    pub c2: Symbol,
    pub s2: Symbol,
    /// Spatial coordinate along a link, and the mode-shape values `φ_ij(x)` as plain symbols
    /// of the integrand (replaced by modal constants after expansion).
    pub x: Symbol,
    pub shape: [Vec<Symbol>; 2],
    /// The foreshortening functions `Ψ_i,jk(x)` (`j ≤ k`, 1-based, `[link][(j, k)]`) as plain
    /// symbols of the integrand, like `shape`; empty for the paper's kinematics.
    pub foreshortening: [Vec<((usize, usize), Symbol)>; 2],
    /// Which kinematics.
    pub kinematics: Kinematics,
    /// Every runtime parameter, in `Params` field order.
    pub params: Vec<Parameter>,
    /// Which optional bodies are present.
    pub structure: Structure,
}

impl Symbols {
    /// The symbols of the model with `n` modes per link and the given structure, created in
    /// one fixed order (coordinates, mode shapes, parameters, trigonometric values, `x`): the
    /// optimised instruction order was measured to depend on the process's history (see
    /// `main.rs`), so this order is part of what makes the output reproducible.
    ///
    /// The foreshortened kinematics' symbols (the functions `Ψ_i,jk(x)` and their modal
    /// constants) come after all of these, so that the paper's modules create exactly the
    /// symbols they always did, in the same order.
    pub fn new(n: usize, structure: Structure, kinematics: Kinematics) -> Symbols {
        let (q, qd) = coordinates(n);
        let shape = [1, 2].map(|i| {
            (1..=n)
                .map(|j| sym(&format!("phi{i}{j}")))
                .collect::<Vec<_>>()
        });
        let mut params = ParameterList {
            structure,
            params: Vec::new(),
        };
        for i in 1..=2 {
            params.link(i, n);
        }
        params.hubs_and_payload();
        let (c1, s1, c2, s2) = (symbol!("c1"), symbol!("s1"), symbol!("c2"), symbol!("s2"));
        let x = symbol!("x");
        // Created last, so that every symbol of the horizontal model keeps its place in the
        // creation order.
        params.gravity();
        let mut foreshortening = [Vec::new(), Vec::new()];
        if kinematics == Kinematics::Foreshortened {
            for (i, functions) in [1, 2].into_iter().zip(foreshortening.iter_mut()) {
                *functions = pairs(n)
                    .into_iter()
                    .map(|(j, k)| ((j, k), sym(&format!("psi{i}{j}{k}"))))
                    .collect();
            }
            for i in 1..=2 {
                params.foreshortening(i, n);
            }
        }
        Symbols {
            n,
            q,
            qd,
            c1,
            s1,
            c2,
            s2,
            x,
            shape,
            foreshortening,
            kinematics,
            params: params.params,
            structure,
        }
    }

    /// The parameter symbol with the given field name (exactly zero for an absent body).
    pub fn p(&self, field: &str) -> Atom {
        if self.structure.omits(field) {
            return Atom::num(0);
        }
        let found = self.params.iter().find(|p| p.field == field);
        Atom::var(
            found
                .unwrap_or_else(|| panic!("no parameter {field}"))
                .symbol,
        )
    }

    /// Number of generalised coordinates.
    pub fn dof(&self) -> usize {
        2 + 2 * self.n
    }

    /// Index of modal coordinate `q_ij` (1-based link and mode) in `Q`.
    pub fn modal_index(&self, link: usize, mode: usize) -> usize {
        2 + (link - 1) * self.n + (mode - 1)
    }
}

/// `Q = [θ1, θ2, q11…q1n, q21…q2n]` and `Q̇`.
fn coordinates(n: usize) -> (Vec<Symbol>, Vec<Symbol>) {
    let mut q = vec![symbol!("th1"), symbol!("th2")];
    let mut qd = vec![symbol!("dth1"), symbol!("dth2")];
    for i in 1..=2 {
        for j in 1..=n {
            q.push(sym(&format!("q{i}{j}")));
            qd.push(sym(&format!("dq{i}{j}")));
        }
    }
    (q, qd)
}

/// The runtime parameters in `Params` field order, without those of absent bodies.
struct ParameterList {
    structure: Structure,
    params: Vec<Parameter>,
}

impl ParameterList {
    /// Appends a parameter unless its body is absent.
    fn add(&mut self, field: String, doc: String, constant: String) {
        if self.structure.omits(&field) {
            return;
        }
        let symbol = sym(&field);
        self.params.push(Parameter {
            field,
            doc,
            constant,
            symbol,
        });
    }

    /// The parameters of link `i` (1-based) with `n` modes: length and mass moments, then
    /// the modal constants of `model_spec`.
    fn link(&mut self, i: usize, n: usize) {
        let li = i - 1;
        self.add(
            format!("l{i}"),
            format!("Length of link {i}, `l_{i}`, m."),
            format!("Constant::Length {{ link: {li} }}"),
        );
        self.add(
            format!("m{i}"),
            format!("Mass of link {i}, `m_{i} = ∫ρ_{i} dx`, kg."),
            format!("Constant::LinkMass {{ link: {li} }}"),
        );
        self.add(
            format!("sx{i}"),
            format!("First mass moment of link {i} about its base, `∫ρ_{i} x dx`, kg m."),
            format!("Constant::LinkFirstMoment {{ link: {li} }}"),
        );
        self.add(
            format!("sxx{i}"),
            format!("Second mass moment of link {i} about its base, `∫ρ_{i} x² dx`, kg m²."),
            format!("Constant::LinkSecondMoment {{ link: {li} }}"),
        );
        self.modal_moments(i, n);
        self.modal_matrices(i, n);
        self.mode_values(i, n);
    }

    /// `∫ρ φ_ij dx` and `∫ρ x φ_ij dx` of each mode.
    fn modal_moments(&mut self, i: usize, n: usize) {
        let li = i - 1;
        for j in 1..=n {
            let mj = j - 1;
            self.add(
                format!("a{i}{j}"),
                format!("`∫ρ_{i} φ_{i}{j} dx`, kg."),
                format!("Constant::ModalFirstMoment {{ link: {li}, mode: {mj} }}"),
            );
            self.add(
                format!("b{i}{j}"),
                format!("`∫ρ_{i} x φ_{i}{j} dx`, kg m."),
                format!("Constant::ModalSecondMoment {{ link: {li}, mode: {mj} }}"),
            );
        }
    }

    /// The upper triangles of the modal mass and stiffness matrices, the mass first.
    fn modal_matrices(&mut self, i: usize, n: usize) {
        let li = i - 1;
        for j in 1..=n {
            for k in j..=n {
                self.add(
                    format!("e{i}{j}{k}"),
                    format!("`∫ρ_{i} φ_{i}{j} φ_{i}{k} dx` (link only, no tip terms), kg."),
                    format!(
                        "Constant::ModalMass {{ link: {li}, row: {}, col: {} }}",
                        j - 1,
                        k - 1
                    ),
                );
            }
        }
        for j in 1..=n {
            for k in j..=n {
                self.add(
                    format!("k{i}{j}{k}"),
                    format!(
                        "Modal stiffness `K_{i},{j}{k} = ∫EI_{i} φ_{i}{j}'' φ_{i}{k}'' dx`, N/m."
                    ),
                    format!(
                        "Constant::ModalStiffness {{ link: {li}, row: {}, col: {} }}",
                        j - 1,
                        k - 1
                    ),
                );
            }
        }
    }

    /// Per mode: its damping, tip deflection and tip slope.
    fn mode_values(&mut self, i: usize, n: usize) {
        let li = i - 1;
        for j in 1..=n {
            let mj = j - 1;
            self.add(
                format!("d{i}{j}"),
                format!("Structural damping of mode {j} of link {i}, `d_{i}{j}`, N s/m."),
                format!("Constant::ModalDamping {{ link: {li}, mode: {mj} }}"),
            );
            self.add(
                format!("tip{i}{j}"),
                format!("Tip deflection `φ_{i}{j}(l_{i})`, dimensionless."),
                format!("Constant::TipDeflection {{ link: {li}, mode: {mj} }}"),
            );
            self.add(
                format!("slope{i}{j}"),
                format!("Tip slope `φ_{i}{j}'(l_{i})`, 1/m."),
                format!("Constant::TipSlope {{ link: {li}, mode: {mj} }}"),
            );
        }
    }

    /// Hub inertias, gear ratios, motor 2 and the payload.
    fn hubs_and_payload(&mut self) {
        let bodies: [(&str, &str, &str); 7] = [
            (
                "jh1",
                "Hub inertia at joint 1, `J_h1`, kg m².",
                "Constant::HubInertia { joint: 0 }",
            ),
            (
                "jh2",
                "Hub inertia at joint 2, `J_h2`, kg m².",
                "Constant::HubInertia { joint: 1 }",
            ),
            (
                "g1",
                "Gear ratio of motor 1, `G_1`, dimensionless.",
                "Constant::GearRatio { joint: 0 }",
            ),
            (
                "g2",
                "Gear ratio of motor 2, `G_2`, dimensionless.",
                "Constant::GearRatio { joint: 1 }",
            ),
            (
                "mh2",
                "Mass of motor 2 at joint 2, `M_h2`, kg.",
                "Constant::Motor2Mass",
            ),
            (
                "mp",
                "Payload mass at the tip of link 2, `M_p`, kg.",
                "Constant::PayloadMass",
            ),
            (
                "jp",
                "Payload rotary inertia, `J_p`, kg m².",
                "Constant::PayloadInertia",
            ),
        ];
        for (field, doc, constant) in bodies {
            self.add(field.into(), doc.into(), constant.into());
        }
    }
}

impl ParameterList {
    /// The gravitational acceleration vector `g⃗ = [gx, gy]` in the base frame: runtime
    /// values, so that gravity is switched on, off or turned without regeneration.
    fn gravity(&mut self) {
        for (axis, name) in ["x", "y"].iter().enumerate() {
            self.add(
                format!("g{name}"),
                format!(
                    "Gravitational acceleration along the base frame's {name} axis, `g⃗ · e_{name}`, m/s²."
                ),
                format!("Constant::Gravity {{ axis: {axis} }}"),
            );
        }
    }
}

/// The index pairs `(j, k)`, `1 ≤ j ≤ k ≤ n`, in row order: the distinct `Ψ_jk = Ψ_kj`.
pub fn pairs(n: usize) -> Vec<(usize, usize)> {
    (1..=n).flat_map(|j| (j..=n).map(move |k| (j, k))).collect()
}

impl ParameterList {
    /// The modal constants of the foreshortened kinematics of link `i` (1-based) with `n`
    /// modes, over the distinct pairs `(j, k)`, `j ≤ k`, of `Ψ_i,jk(x) = ∫₀ˣ φ_ij' φ_ik' dξ`:
    /// its tip value, `∫ρ Ψ`, `∫ρ x Ψ`, `∫ρ φ_l Ψ` and `∫ρ Ψ_jk Ψ_lm` (`(j, k) ≤ (l, m)`).
    fn foreshortening(&mut self, i: usize, n: usize) {
        let li = i - 1;
        let pairs = pairs(n);
        for &(j, k) in &pairs {
            let (r, c) = (j - 1, k - 1);
            self.add(
                format!("ftip{i}{j}{k}"),
                format!("Tip foreshortening function `Ψ_{i},{j}{k}(l_{i}) = ∫₀^l φ_{i}{j}' φ_{i}{k}' dx`, 1/m."),
                format!("Constant::TipForeshortening {{ link: {li}, row: {r}, col: {c} }}"),
            );
        }
        for &(j, k) in &pairs {
            let (r, c) = (j - 1, k - 1);
            self.add(
                format!("fi{i}{j}{k}"),
                format!("`∫ρ_{i} Ψ_{i},{j}{k} dx`, kg/m."),
                format!("Constant::ForeshorteningIntegral {{ link: {li}, row: {r}, col: {c} }}"),
            );
        }
        for &(j, k) in &pairs {
            let (r, c) = (j - 1, k - 1);
            self.add(
                format!("fx{i}{j}{k}"),
                format!("`∫ρ_{i} x Ψ_{i},{j}{k} dx`, kg."),
                format!("Constant::ForeshorteningFirstMoment {{ link: {li}, row: {r}, col: {c} }}"),
            );
        }
        for l in 1..=n {
            for &(j, k) in &pairs {
                let (r, c) = (j - 1, k - 1);
                self.add(
                    format!("fp{i}{l}{j}{k}"),
                    format!("`∫ρ_{i} φ_{i}{l} Ψ_{i},{j}{k} dx`, kg/m."),
                    format!(
                        "Constant::ForeshorteningModalMoment {{ link: {li}, mode: {}, row: {r}, col: {c} }}",
                        l - 1
                    ),
                );
            }
        }
        for (a, &(j, k)) in pairs.iter().enumerate() {
            for &(l, m) in &pairs[a..] {
                self.add(
                    format!("ff{i}{j}{k}{l}{m}"),
                    format!("`∫ρ_{i} Ψ_{i},{j}{k} Ψ_{i},{l}{m} dx`, kg/m²."),
                    format!(
                        "Constant::ForeshorteningProduct {{ link: {li}, first: [{}, {}], second: [{}, {}] }}",
                        j - 1,
                        k - 1,
                        l - 1,
                        m - 1
                    ),
                );
            }
        }
    }
}

/// The Symbolica symbol of the given name (in this crate's namespace).
pub fn sym(name: &str) -> Symbol {
    symbol!(name)
}
