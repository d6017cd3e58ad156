//! Renders the derivation into Rust source through the askama templates in `templates/`.
//!
//! Each state-dependent function is emitted once, over a scalar type `S` (the module's
//! `generic` submodule, see `emit`); its `f64` function calls that body at `S = f64`, so the
//! two cannot drift apart and the `f64` code is the same arithmetic as before it was generic.

use crate::derive::{AccelerationJacobianTerms, Derivation};
use crate::emit::{emit, Input, Kind, OpCount};
use crate::symbols::{Kinematics, Parameter, Structure, Symbols};
use askama::Template;
use symbolica::prelude::*;

/// Horner-scheme iterations of Symbolica's optimiser. Measured for 2 modes per link
/// (`dynamics_terms` operations): 10 → 2335, 50 → 1498, 200 → 1116, 500 → 955; 200 keeps the
/// whole generation near half a minute.
const HORNER_ITERATIONS: usize = 200;

/// One emitted function.
pub struct Function {
    pub name: String,
    pub doc: String,
    /// The `f64` signature.
    pub signature: String,
    pub returns: bool,
    pub lines: Vec<String>,
    pub ops: OpCount,
    /// The scalar-generic body that the `f64` function calls, if the function depends on the
    /// state.
    pub generic: Option<GenericFunction>,
}

/// The scalar-generic twin of a function, in the module's `generic` submodule.
pub struct GenericFunction {
    /// The signature over `S: Scalar`.
    pub signature: String,
    pub lines: Vec<String>,
}

/// A signature template (`{S}` stands for the scalar type) with the scalar type `scalar`.
fn instantiate(signature: &str, scalar: &str) -> String {
    if scalar == "f64" {
        signature
            .replace("JointTrig<{S}>", "JointTrig")
            .replace("{S}", "f64")
    } else {
        signature.replace("{S}", scalar)
    }
}

/// The call of the generic body with the arguments of `signature`, as the `f64` function's
/// body.
fn generic_call(name: &str, signature: &str, returns: bool) -> String {
    let arguments: Vec<&str> = signature
        .split(", ")
        .map(|argument| argument.split(':').next().unwrap_or(argument).trim())
        .collect();
    let call = format!("generic::{name}({})", arguments.join(", "));
    if returns {
        call
    } else {
        format!("{call};")
    }
}

#[derive(Template)]
#[template(path = "module.rs.txt", escape = "none")]
struct ModuleTemplate {
    n: usize,
    structure_text: String,
    command_text: String,
    dof: usize,
    modal_names: Vec<String>,
    params: Vec<Parameter>,
    functions: Vec<Function>,
    /// The lengths of `T_i e_y` as the comment of `link_normals` states them.
    normal_lengths: String,
}

/// One module that `lib.rs` declares.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LibraryModule {
    /// Module name, `modesN` (with `_foreshortened`, `_without_…`).
    pub name: String,
    /// Assumed modes per link, `N`.
    pub modes_per_link: usize,
    /// The kinematics it is derived with.
    pub kinematics: Kinematics,
}

#[derive(Template)]
#[template(path = "lib.rs.txt", escape = "none")]
struct LibraryTemplate<'a> {
    /// Every module, in declaration order.
    modules: &'a [LibraryModule],
    /// Those with the paper's kinematics (`MODULES`, `with_module!`).
    paper: Vec<&'a LibraryModule>,
    /// Those with the foreshortened kinematics (`FORESHORTENED_MODULES`,
    /// `with_foreshortened_module!`).
    foreshortened: Vec<&'a LibraryModule>,
}

/// `generated/src/lib.rs` declaring `modules`, with `MODULES` and the dispatch macro
/// `with_module!` over those of the paper's kinematics, and `FORESHORTENED_MODULES` and
/// `with_foreshortened_module!` over the foreshortened ones.
pub fn library(modules: &[LibraryModule]) -> String {
    let of = |kinematics: Kinematics| -> Vec<&LibraryModule> {
        modules
            .iter()
            .filter(|m| m.kinematics == kinematics)
            .collect()
    };
    LibraryTemplate {
        modules,
        paper: of(Kinematics::Paper),
        foreshortened: of(Kinematics::Foreshortened),
    }
    .render()
    .expect("lib.rs template renders")
}

/// `generated/src/modesN.rs` (or a module of a reduced structure): the derivation, its
/// closed-form functions in order, then the constant matrices of eq. 27.
pub fn module(n: usize, structure: Structure, kinematics: Kinematics) -> String {
    let s = Symbols::new(n, structure, kinematics);
    let d = Derivation::new(&s);
    let mut functions = ClosedForms::new(&s);
    functions.dynamics(&d);
    functions.energies(&d);
    functions.tip_kinematics(&d);
    functions.linearisation(&s, &d);
    let mut functions = functions.functions;
    functions.extend(constant_matrices(&s));
    let (structure_text, command_text) = provenance(n, structure, kinematics);
    ModuleTemplate {
        n,
        structure_text,
        command_text,
        dof: s.dof(),
        modal_names: (1..=2)
            .flat_map(|i| (1..=n).map(move |j| format!("q{i}{j}")))
            .collect(),
        params: s.params.clone(),
        functions,
        normal_lengths: normal_lengths(kinematics).to_string(),
    }
    .render()
    .expect("module template renders")
}

/// Argument lists of the emitted functions (templates, `{S}` the scalar type): the
/// configuration, and configuration and rate.
const STATE: &str = "p: &Params, q: &[{S}; DOF], trig: &JointTrig<{S}>";
const STATE_RATE: &str = "p: &Params, q: &[{S}; DOF], qd: &[{S}; DOF], trig: &JointTrig<{S}>";

/// The functions emitted from symbolic expressions through Symbolica's evaluator.
struct ClosedForms {
    /// How each symbol is read in the emitted Rust.
    inputs: Vec<Input>,
    kinematics: Kinematics,
    dof: usize,
    functions: Vec<Function>,
}

/// `M(Q)` as emitted: its upper triangle (it is symmetric), and the statements that mirror
/// it into the lower one.
struct MassMatrixOutputs {
    exprs: Vec<Atom>,
    outputs: Vec<String>,
    mirror: Vec<String>,
}

impl MassMatrixOutputs {
    fn new(d: &Derivation, dof: usize) -> MassMatrixOutputs {
        let upper: Vec<(usize, usize)> = (0..dof)
            .flat_map(|a| (a..dof).map(move |b| (a, b)))
            .collect();
        MassMatrixOutputs {
            exprs: upper
                .iter()
                .map(|&(a, b)| d.mass_matrix[a][b].clone())
                .collect(),
            outputs: upper.iter().map(|&(a, b)| format!("m[{a}][{b}]")).collect(),
            mirror: upper
                .iter()
                .filter(|(a, b)| a != b)
                .map(|(a, b)| format!("m[{b}][{a}] = m[{a}][{b}];"))
                .collect(),
        }
    }
}

impl ClosedForms {
    /// The evaluator inputs: every parameter `p.*` (`f64`), then `q[k]`, `qd[k]` interleaved,
    /// then the joint-angle cosines and sines (all of type `S`).
    fn new(s: &Symbols) -> ClosedForms {
        let mut inputs: Vec<Input> = s
            .params
            .iter()
            .map(|p| Input {
                symbol: p.symbol,
                rust: format!("p.{}", p.field),
                kind: Kind::Real,
            })
            .collect();
        for k in 0..s.dof() {
            inputs.push(Input {
                symbol: s.q[k],
                rust: format!("q[{k}]"),
                kind: Kind::Scalar,
            });
            inputs.push(Input {
                symbol: s.qd[k],
                rust: format!("qd[{k}]"),
                kind: Kind::Scalar,
            });
        }
        for (symbol, rust) in [
            (s.c1, "trig.cos[0]"),
            (s.s1, "trig.sin[0]"),
            (s.c2, "trig.cos[1]"),
            (s.s2, "trig.sin[1]"),
        ] {
            inputs.push(Input {
                symbol,
                rust: rust.into(),
                kind: Kind::Scalar,
            });
        }
        ClosedForms {
            inputs,
            kinematics: s.kinematics,
            dof: s.dof(),
            functions: Vec::new(),
        }
    }

    /// Emits a function that writes `outputs[i] = exprs[i]`, then the statements `extra`:
    /// its generic body and the `f64` function that calls it. `signature` is a template
    /// (`{S}` the scalar type).
    fn push(
        &mut self,
        name: &str,
        doc: &str,
        signature: String,
        exprs: Vec<Atom>,
        outputs: Vec<String>,
        extra: &[String],
    ) {
        let body = emit(&exprs, &self.inputs, &outputs, HORNER_ITERATIONS);
        let mut lines = body.lines;
        lines.extend(extra.iter().cloned());
        self.push_generic(name, doc, &signature, false, lines, body.ops);
    }

    /// Emits a function that returns the value of `expr`.
    fn push_scalar(&mut self, name: &str, doc: &str, signature: &str, expr: &Atom) {
        let body = emit(
            std::slice::from_ref(expr),
            &self.inputs,
            &["let out".to_string()],
            HORNER_ITERATIONS,
        );
        let mut lines = body.lines;
        lines.push("out".into());
        self.push_generic(name, doc, signature, true, lines, body.ops);
    }

    /// The generic function with body `lines`, and its `f64` instance.
    fn push_generic(
        &mut self,
        name: &str,
        doc: &str,
        signature: &str,
        returns: bool,
        lines: Vec<String>,
        ops: OpCount,
    ) {
        self.functions.push(Function {
            name: name.into(),
            doc: doc_comment(doc),
            signature: instantiate(signature, "f64"),
            returns,
            lines: vec![generic_call(name, signature, returns)],
            ops,
            generic: Some(GenericFunction {
                signature: instantiate(signature, "S"),
                lines,
            }),
        });
    }

    /// `name[0]`, …, `name[DOF − 1]`.
    fn vector_outputs(&self, name: &str) -> Vec<String> {
        (0..self.dof).map(|k| format!("{name}[{k}]")).collect()
    }

    /// The terms of eq. 27: `M`, the rigid terms `f`, the coupling terms `g`, and the two
    /// combined functions (`M, f, g` and `M, h`) that share common subexpressions.
    fn dynamics(&mut self, d: &Derivation) {
        let mass = MassMatrixOutputs::new(d, self.dof);
        self.push(
            "mass_matrix",
            "Mass matrix `M(Q)` of eq. 27, `M_ab = ∂²T/∂Q̇_a∂Q̇_b` (symmetric, positive definite).\n\n- `q`: `Q` (rad for θ, m for the modal coordinates); `trig`: cos and sin of θ1, θ2.\n- `m`: out, `DOF × DOF`, kg / kg m / kg m² by block.",
            format!("{STATE}, m: &mut [[{{S}}; DOF]; DOF]"),
            mass.exprs.clone(),
            mass.outputs.clone(),
            &mass.mirror,
        );
        self.push(
            "rigid_terms",
            "Rigid terms `f(θ, θ̇)` of eq. 27: the bias `h` at `q = q̇ = 0` (the Coriolis and\ncentrifugal forces of the rigid arm).\n\n- `qd`: `Q̇` (only θ̇ is read); `f`: out, N m in the joint rows, N in the modal rows.",
            format!("{STATE_RATE}, f: &mut [{{S}}; DOF]"),
            d.rigid_terms.clone(),
            self.vector_outputs("f"),
            &[],
        );
        self.push(
            "coupling_terms",
            "Coupling terms `g(Q, Q̇) = h − f` of eq. 27, with the bias `h = Ṁ Q̇ − ∂T/∂Q`.\n\n- `g`: out, N m in the joint rows, N in the modal rows.",
            format!("{STATE_RATE}, g: &mut [{{S}}; DOF]"),
            d.coupling_terms.clone(),
            self.vector_outputs("g"),
            &[],
        );
        let mut all_exprs = mass.exprs.clone();
        all_exprs.extend(d.rigid_terms.iter().cloned());
        all_exprs.extend(d.coupling_terms.iter().cloned());
        let mut all_outputs = mass.outputs.clone();
        all_outputs.extend(self.vector_outputs("f"));
        all_outputs.extend(self.vector_outputs("g"));
        self.push(
            "dynamics_terms",
            "`M(Q)`, the rigid terms `f(θ, θ̇)` and the coupling terms `g(Q, Q̇)` of eq. 27 together,\nsharing common subexpressions.\n\nSame units as [`mass_matrix`], [`rigid_terms`], [`coupling_terms`].",
            format!("{STATE_RATE}, m: &mut [[{{S}}; DOF]; DOF], f: &mut [{{S}}; DOF], g: &mut [{{S}}; DOF]"),
            all_exprs,
            all_outputs,
            &mass.mirror,
        );
        let mut mh_exprs = mass.exprs;
        mh_exprs.extend(d.bias());
        let mut mh_outputs = mass.outputs;
        mh_outputs.extend(self.vector_outputs("h"));
        self.push(
            "mass_matrix_and_bias",
            "`M(Q)` and the bias `h(Q, Q̇) = f + g = Ṁ Q̇ − ∂T/∂Q` together: what forward dynamics\nneeds.\n\n- `m`: out, as [`mass_matrix`]; `h`: out, N m in the joint rows, N in the modal rows.",
            format!("{STATE_RATE}, m: &mut [[{{S}}; DOF]; DOF], h: &mut [{{S}}; DOF]"),
            mh_exprs,
            mh_outputs,
            &mass.mirror,
        );
    }

    /// Kinetic and potential energy, and the gravity force.
    fn energies(&mut self, d: &Derivation) {
        self.push_scalar(
            "kinetic_energy",
            "Kinetic energy `T(Q, Q̇)` (eqs. 6–13: hubs, links, motor 2, payload), J.",
            STATE_RATE,
            &d.kinetic_energy,
        );
        self.push_scalar(
            "potential_energy",
            "Potential energy `U = U_e + U_g`, J: the strain energy `U_e(q) = ½ Σ_i Σ_jk K_i,jk q_ij q_ik`\n(eq. 14) plus the gravity potential `U_g(Q) = −g⃗ · (Σ_i ∫ρ_i r_i dx + M_h2 p_2 + M_p p_3)`\n(zero for `gx = gy = 0`, the paper's horizontal arm).",
            STATE,
            &d.potential_energy,
        );
        self.push(
            "gravity_terms",
            "Generalised gravity force `G(Q) = ∂U_g/∂Q` (MODEL.md \"Gravity\"), the gravity part of the\nequations of motion `M Q̈ + h + G + D Q̇ + K Q = B τ`; exactly zero for `gx = gy = 0`.\n\n- `gravity`: out, N m in the joint rows, N in the modal rows.",
            format!("{STATE}, gravity: &mut [{{S}}; DOF]"),
            d.gravity_terms.clone(),
            self.vector_outputs("gravity"),
            &[],
        );
    }

    /// Positions, Jacobians and velocity products of joint 2 and the tip, and the link
    /// normals.
    fn tip_kinematics(&mut self, d: &Derivation) {
        let tip_outputs: Vec<String> = (0..2)
            .flat_map(|t| (0..2).map(move |a| format!("out[{t}][{a}]")))
            .collect();
        let dof = self.dof;
        self.push(
            "tip_positions",
            "Inertial positions `[p_2, p_3]` of joint 2 and of the tip (eq. 5), m.",
            format!("{STATE}, out: &mut [[{{S}}; 2]; 2]"),
            d.tip_positions
                .iter()
                .flat_map(|p| p.iter().cloned())
                .collect(),
            tip_outputs.clone(),
            &[],
        );
        self.push(
            "tip_jacobians",
            "Jacobians `J_i = ∂p_i/∂Q` of `p_2`, `p_3`: `out[tip][axis][k]`, m/rad or m/m.",
            format!("{STATE}, out: &mut [[[{{S}}; DOF]; 2]; 2]"),
            d.tip_jacobians
                .iter()
                .flat_map(|j| j.iter().flat_map(|row| row.iter().cloned()))
                .collect(),
            (0..2)
                .flat_map(|t| {
                    (0..2).flat_map(move |a| (0..dof).map(move |k| format!("out[{t}][{a}][{k}]")))
                })
                .collect(),
            &[],
        );
        self.push(
            "tip_velocity_products",
            "Velocity-product terms `J̇ Q̇` of `p_2`, `p_3`, so that `p̈ = J Q̈ + J̇ Q̇`, m/s².",
            format!("{STATE_RATE}, out: &mut [[{{S}}; 2]; 2]"),
            d.tip_velocity_products
                .iter()
                .flat_map(|p| p.iter().cloned())
                .collect(),
            tip_outputs.clone(),
            &[],
        );
        let normal_doc = match self.kinematics {
            Kinematics::Paper => "Transverse directions `T_i e_y` of link 1 and link 2 (not normalised: `|T_2 e_y| = √(1 + v_1'(l_1)²)`\nwith the linearised `E_1`), dimensionless.",
            Kinematics::Foreshortened => "Transverse directions `T_i e_y` of link 1 and link 2 (not normalised: `|T_2 e_y| = √(1 + v_1'(l_1)⁴/4)`\nwith the second-order `E_1`), dimensionless.",
        };
        self.push(
            "link_normal_directions",
            normal_doc,
            format!("{STATE}, out: &mut [[{{S}}; 2]; 2]"),
            d.normal_directions
                .iter()
                .flat_map(|p| p.iter().cloned())
                .collect(),
            tip_outputs,
            &[],
        );
    }

    /// The exact derivatives of eq. 27 for the linearisation: `∂(M w + h)/∂Q` and `∂h/∂Q̇` in
    /// one function (one call is faster than separate `∂h` and `∂(M w)` functions: they
    /// share subexpressions), and the gravity stiffness `∂G/∂Q` in its own, which the
    /// horizontal arm skips. Derived after every other function is emitted, so that their
    /// text does not depend on this work; the vector `w` is an input of the first alone.
    fn linearisation(&mut self, s: &Symbols, d: &Derivation) {
        let dof = self.dof;
        let w: Vec<Symbol> = (0..dof)
            .map(|k| crate::symbols::sym(&format!("w{k}")))
            .collect();
        let terms = AccelerationJacobianTerms::new(s, d, &w);
        let matrix_outputs = |name: &str| -> Vec<String> {
            (0..dof)
                .flat_map(|a| (0..dof).map(move |k| format!("{name}[{a}][{k}]")))
                .collect()
        };
        let gravity_stiffness: Vec<Atom> = terms.gravity_stiffness.into_iter().flatten().collect();
        let mut exprs: Vec<Atom> = terms.by_coordinates.into_iter().flatten().collect();
        exprs.extend(terms.by_rates.into_iter().flatten());
        let mut outputs = matrix_outputs("by_q");
        outputs.extend(matrix_outputs("by_qd"));
        let base_inputs = self.inputs.len();
        self.inputs
            .extend(w.iter().enumerate().map(|(k, &symbol)| Input {
                symbol,
                rust: format!("w[{k}]"),
                kind: Kind::Scalar,
            }));
        self.push(
            "acceleration_jacobian_terms",
            "Exact first derivatives of eq. 27 for its linearisation (Symbolica's `derivative` of the\nexpressions of [`mass_matrix_and_bias`]): `by_q[a][k] = ∂(M(Q) w + h)_a/∂Q_k` and\n`by_qd[a][k] = ∂h_a/∂Q̇_k`. With `w = Q̈` and [`gravity_stiffness`] added to `by_q` these are\nthe Jacobians of eq. 27 less `K`, `D` (what the state matrix `A` needs); with `w = 0`,\n`by_q = ∂h/∂Q`, so `∂(M w)/∂Q = by_q(w) − by_q(0)`.\n\n- `w`: a vector of accelerations (rad/s², m/s²); `by_q`, `by_qd`: out, `DOF × DOF`.",
            format!("{STATE_RATE}, w: &[{{S}}; DOF], by_q: &mut [[{{S}}; DOF]; DOF], by_qd: &mut [[{{S}}; DOF]; DOF]"),
            exprs,
            outputs,
            &[],
        );
        self.inputs.truncate(base_inputs);
        self.push(
            "gravity_stiffness",
            "Gravity stiffness `∂G_a/∂Q_k` (Symbolica's `derivative` of [`gravity_terms`]), the gravity\npart of the linearisation's `∂Q̈/∂Q`; exactly zero for `gx = gy = 0`.\n\n- `stiffness`: out, `DOF × DOF`, N m / rad, N m / m, N / rad, N / m by block.",
            format!("{STATE}, stiffness: &mut [[{{S}}; DOF]; DOF]"),
            gravity_stiffness,
            matrix_outputs("stiffness"),
            &[],
        );
    }
}

/// `///` lines of a function's doc text.
fn doc_comment(doc: &str) -> String {
    doc.trim()
        .lines()
        .map(|l| format!("/// {l}").trim_end().to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The constant matrices of eq. 27 (`K`, `D`) and the generalised forces `G τ`: plain
/// copies of parameters, written without the evaluator.
fn constant_matrices(s: &Symbols) -> Vec<Function> {
    let mut k_lines = vec!["*k = [[0.0; DOF]; DOF];".to_string()];
    let mut d_lines = vec!["*d = [[0.0; DOF]; DOF];".to_string()];
    for i in 1..=2 {
        for j in 1..=s.n {
            let a = s.modal_index(i, j);
            d_lines.push(format!("d[{a}][{a}] = p.d{i}{j};"));
            for k in 1..=s.n {
                let b = s.modal_index(i, k);
                k_lines.push(format!("k[{a}][{b}] = p.k{i}{}{};", j.min(k), j.max(k)));
            }
        }
    }
    vec![
        Function {
            name: "stiffness_matrix".into(),
            doc: "/// Stiffness matrix `K` of eq. 27 in `DOF × DOF` form (zero rigid rows and columns), N/m.".into(),
            signature: "p: &Params, k: &mut [[f64; DOF]; DOF]".into(),
            returns: false,
            lines: k_lines,
            ops: OpCount::default(),
            generic: None,
        },
        Function {
            name: "damping_matrix".into(),
            doc: "/// Damping matrix `D = diag(d_ij)` of eq. 27 in `DOF × DOF` form, N s/m.".into(),
            signature: "p: &Params, d: &mut [[f64; DOF]; DOF]".into(),
            returns: false,
            lines: d_lines,
            ops: OpCount::default(),
            generic: None,
        },
        Function {
            name: "generalized_forces".into(),
            doc: "/// Generalised forces `[G_1 τ_1, G_2 τ_2, 0, …]` of eq. 27 from the motor torques `tau`, N m.".into(),
            signature: "p: &Params, tau: &[f64; 2], out: &mut [f64; DOF]".into(),
            returns: false,
            lines: vec![
                "*out = [0.0; DOF];".to_string(),
                "out[0] = p.g1 * tau[0];".into(),
                "out[1] = p.g2 * tau[1];".into(),
            ],
            ops: OpCount {
                additions: 0,
                multiplications: 2,
                divisions: 0,
            },
            generic: None,
        },
    ]
}

/// The lengths of `T_1 e_y`, `T_2 e_y` that the comment in `link_normals` states.
fn normal_lengths(kinematics: Kinematics) -> &'static str {
    match kinematics {
        Kinematics::Paper => "`|T_1 e_y| = 1` and `|T_2 e_y| = √(1 + v_1'(l_1)²)`",
        Kinematics::Foreshortened => "`|T_1 e_y| = 1` and `|T_2 e_y| = √(1 + v_1'(l_1)⁴/4)`",
    }
}

/// The preamble's account of the structure and of the command that regenerates the file.
fn provenance(n: usize, structure: Structure, kinematics: Kinematics) -> (String, String) {
    if kinematics == Kinematics::Foreshortened {
        let (structure_text, command_text) = provenance(n, structure, Kinematics::Paper);
        let command_text = if structure == Structure::FULL {
            command_text
        } else {
            command_text.replace(" --out DIR", " --kinematics foreshortened --out DIR")
        };
        return (
            format!(
                "{structure_text}, with the foreshortened\n//! kinematics of MODEL.md \"Foreshortening\" (a link shortens as it bends, `E_1` to second\n//! order)"
            ),
            command_text,
        );
    }
    if structure == Structure::FULL {
        (
            "(hub inertias, motor-2 mass, payload mass and\n//! payload inertia all present as runtime parameters)".to_string(),
            "Regenerate with `cargo codegen`\n//! (`cargo run -p codegen --release`); `cargo codegen --check` fails when this file is stale.".to_string(),
        )
    } else {
        let absent = structure.absent().join(",");
        (
            format!("(left out, exactly zero: `{absent}`;\n//! the other bodies present as runtime parameters)"),
            format!("Regenerate with\n//! `cargo codegen --modes {n} --without {absent} --out DIR`."),
        )
    }
}
