//! Renders the derivation into Rust source through the askama templates in `templates/`.

use crate::derive::Derivation;
use crate::emit::{emit, Input, OpCount};
use crate::symbols::{Parameter, Structure, Symbols};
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
    pub signature: String,
    pub returns: bool,
    pub lines: Vec<String>,
    pub ops: OpCount,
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
}

#[derive(Template)]
#[template(path = "lib.rs.txt", escape = "none")]
struct LibraryTemplate {
    modules: Vec<String>,
}

/// `generated/src/lib.rs` for the given module names.
pub fn library(modules: &[String]) -> String {
    LibraryTemplate {
        modules: modules.to_vec(),
    }
    .render()
    .expect("lib.rs template renders")
}

/// `generated/src/modesN.rs` (or a module of a reduced structure).
pub fn module(n: usize, structure: Structure) -> String {
    let s = Symbols::new(n, structure);
    let d = Derivation::new(&s);
    let dof = s.dof();
    let mut inputs: Vec<Input> = s
        .params
        .iter()
        .map(|p| Input {
            symbol: p.symbol,
            rust: format!("p.{}", p.field),
        })
        .collect();
    for k in 0..dof {
        inputs.push(Input {
            symbol: s.q[k],
            rust: format!("q[{k}]"),
        });
        inputs.push(Input {
            symbol: s.qd[k],
            rust: format!("qd[{k}]"),
        });
    }
    inputs.push(Input {
        symbol: s.c1,
        rust: "trig.cos[0]".into(),
    });
    inputs.push(Input {
        symbol: s.s1,
        rust: "trig.sin[0]".into(),
    });
    inputs.push(Input {
        symbol: s.c2,
        rust: "trig.cos[1]".into(),
    });
    inputs.push(Input {
        symbol: s.s2,
        rust: "trig.sin[1]".into(),
    });

    let state = "p: &Params, q: &[f64; DOF], trig: &JointTrig";
    let state_rate = "p: &Params, q: &[f64; DOF], qd: &[f64; DOF], trig: &JointTrig";
    let upper: Vec<(usize, usize)> = (0..dof)
        .flat_map(|a| (a..dof).map(move |b| (a, b)))
        .collect();
    let mass_exprs: Vec<Atom> = upper
        .iter()
        .map(|&(a, b)| d.mass_matrix[a][b].clone())
        .collect();
    let mass_outputs: Vec<String> = upper.iter().map(|&(a, b)| format!("m[{a}][{b}]")).collect();
    let mirror: Vec<String> = upper
        .iter()
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("m[{b}][{a}] = m[{a}][{b}];"))
        .collect();
    let vector_outputs =
        |name: &str| -> Vec<String> { (0..dof).map(|k| format!("{name}[{k}]")).collect() };

    let mut functions = Vec::new();
    let mut add = |name: &str,
                   doc: &str,
                   signature: String,
                   exprs: Vec<Atom>,
                   outputs: Vec<String>,
                   extra: &[String],
                   returns: bool| {
        let body = emit(&exprs, &inputs, &outputs, HORNER_ITERATIONS);
        let mut lines = body.lines;
        lines.extend(extra.iter().cloned());
        if returns {
            lines.push("out".into());
        }
        functions.push(Function {
            name: name.into(),
            doc: doc
                .trim()
                .lines()
                .map(|l| format!("/// {l}").trim_end().to_string())
                .collect::<Vec<_>>()
                .join("\n"),
            signature,
            returns,
            lines,
            ops: body.ops,
        });
    };

    add(
        "mass_matrix",
        "Mass matrix `M(Q)` of eq. 27, `M_ab = ∂²T/∂Q̇_a∂Q̇_b` (symmetric, positive definite).\n\n- `q`: `Q` (rad for θ, m for the modal coordinates); `trig`: cos and sin of θ1, θ2.\n- `m`: out, `DOF × DOF`, kg / kg m / kg m² by block.",
        format!("{state}, m: &mut [[f64; DOF]; DOF]"),
        mass_exprs.clone(),
        mass_outputs.clone(),
        &mirror,
        false,
    );
    add(
        "rigid_velocity_terms",
        "Rigid Coriolis and centrifugal vector `f(θ, θ̇)` of eq. 27: `h` at `q = q̇ = 0`.\n\n- `qd`: `Q̇` (only θ̇ is read); `f`: out, N m in the joint rows, N in the modal rows.",
        format!("{state_rate}, f: &mut [f64; DOF]"),
        d.rigid_velocity_terms.clone(),
        vector_outputs("f"),
        &[],
        false,
    );
    add(
        "coupling_terms",
        "Interaction vector `g(Q, Q̇) = h − f` of eq. 27, `h = Ṁ Q̇ − ∂T/∂Q`.\n\n- `g`: out, N m in the joint rows, N in the modal rows.",
        format!("{state_rate}, g: &mut [f64; DOF]"),
        d.coupling_terms.clone(),
        vector_outputs("g"),
        &[],
        false,
    );
    let mut all_exprs = mass_exprs.clone();
    all_exprs.extend(d.rigid_velocity_terms.iter().cloned());
    all_exprs.extend(d.coupling_terms.iter().cloned());
    let mut all_outputs = mass_outputs.clone();
    all_outputs.extend(vector_outputs("f"));
    all_outputs.extend(vector_outputs("g"));
    add(
        "dynamics_terms",
        "`M(Q)`, `f(θ, θ̇)` and `g(Q, Q̇)` of eq. 27 together, sharing common subexpressions.\n\nSame units as [`mass_matrix`], [`rigid_velocity_terms`], [`coupling_terms`].",
        format!("{state_rate}, m: &mut [[f64; DOF]; DOF], f: &mut [f64; DOF], g: &mut [f64; DOF]"),
        all_exprs,
        all_outputs,
        &mirror,
        false,
    );
    let bias: Vec<Atom> = d
        .rigid_velocity_terms
        .iter()
        .zip(&d.coupling_terms)
        .map(|(f, g)| (f + g).expand())
        .collect();
    let mut mh_exprs = mass_exprs.clone();
    mh_exprs.extend(bias);
    let mut mh_outputs = mass_outputs;
    mh_outputs.extend(vector_outputs("h"));
    add(
        "mass_matrix_and_bias",
        "`M(Q)` and `h(Q, Q̇) = f + g = Ṁ Q̇ − ∂T/∂Q` together: what forward dynamics needs.\n\n- `m`: out, as [`mass_matrix`]; `h`: out, N m in the joint rows, N in the modal rows.",
        format!("{state_rate}, m: &mut [[f64; DOF]; DOF], h: &mut [f64; DOF]"),
        mh_exprs,
        mh_outputs,
        &mirror,
        false,
    );
    add(
        "kinetic_energy",
        "Kinetic energy `T(Q, Q̇)` (eqs. 6–13: hubs, links, motor 2, payload), J.",
        state_rate.to_string(),
        vec![d.kinetic_energy.clone()],
        vec!["let out".into()],
        &[],
        true,
    );
    add(
        "potential_energy",
        "Strain energy `U(q) = ½ Σ_i Σ_jk K_i,jk q_ij q_ik` (eq. 14), J.",
        state.to_string(),
        vec![d.potential_energy.clone()],
        vec!["let out".into()],
        &[],
        true,
    );
    let tip_outputs: Vec<String> = (0..2)
        .flat_map(|t| (0..2).map(move |a| format!("out[{t}][{a}]")))
        .collect();
    add(
        "tip_positions",
        "Inertial positions `[p_2, p_3]` of joint 2 and of the tip (eq. 5), m.",
        format!("{state}, out: &mut [[f64; 2]; 2]"),
        d.tip_positions
            .iter()
            .flat_map(|p| p.iter().cloned())
            .collect(),
        tip_outputs.clone(),
        &[],
        false,
    );
    add(
        "tip_jacobians",
        "Jacobians `J_i = ∂p_i/∂Q` of `p_2`, `p_3`: `out[tip][axis][k]`, m/rad or m/m.",
        format!("{state}, out: &mut [[[f64; DOF]; 2]; 2]"),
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
        false,
    );
    add(
        "tip_velocity_products",
        "Velocity-product terms `J̇ Q̇` of `p_2`, `p_3`, so that `p̈ = J Q̈ + J̇ Q̇`, m/s².",
        format!("{state_rate}, out: &mut [[f64; 2]; 2]"),
        d.tip_velocity_products
            .iter()
            .flat_map(|p| p.iter().cloned())
            .collect(),
        tip_outputs.clone(),
        &[],
        false,
    );
    add(
        "link_normal_directions",
        "Transverse directions `T_i e_y` of link 1 and link 2 (not normalised: `|T_2 e_y| = √(1 + v_1'(l_1)²)`\nwith the linearised `E_1`), dimensionless.",
        format!("{state}, out: &mut [[f64; 2]; 2]"),
        d.normal_directions.iter().flat_map(|p| p.iter().cloned()).collect(),
        tip_outputs,
        &[],
        false,
    );

    // Constant matrices of eq. 27: plain copies of parameters.
    let mut k_lines = vec!["*k = [[0.0; DOF]; DOF];".to_string()];
    let mut d_lines = vec!["*d = [[0.0; DOF]; DOF];".to_string()];
    for i in 1..=2 {
        for j in 1..=n {
            let a = s.modal_index(i, j);
            d_lines.push(format!("d[{a}][{a}] = p.d{i}{j};"));
            for k in 1..=n {
                let b = s.modal_index(i, k);
                k_lines.push(format!("k[{a}][{b}] = p.k{i}{}{};", j.min(k), j.max(k)));
            }
        }
    }
    functions.push(Function { name: "stiffness_matrix".into(), doc: "/// Stiffness matrix `K` of eq. 27 in `DOF × DOF` form (zero rigid rows and columns), N/m.".into(), signature: "p: &Params, k: &mut [[f64; DOF]; DOF]".into(), returns: false, lines: k_lines, ops: OpCount::default() });
    functions.push(Function {
        name: "damping_matrix".into(),
        doc: "/// Damping matrix `D = diag(d_ij)` of eq. 27 in `DOF × DOF` form, N s/m.".into(),
        signature: "p: &Params, d: &mut [[f64; DOF]; DOF]".into(),
        returns: false,
        lines: d_lines,
        ops: OpCount::default(),
    });
    let force_lines = vec![
        "*out = [0.0; DOF];".to_string(),
        "out[0] = p.g1 * tau[0];".into(),
        "out[1] = p.g2 * tau[1];".into(),
    ];
    functions.push(Function { name: "generalized_forces".into(), doc: "/// Generalised forces `[G_1 τ_1, G_2 τ_2, 0, …]` of eq. 27 from the motor torques `tau`, N m.".into(), signature: "p: &Params, tau: &[f64; 2], out: &mut [f64; DOF]".into(), returns: false, lines: force_lines, ops: OpCount { additions: 0, multiplications: 2, divisions: 0 } });

    let modal_names = (1..=2)
        .flat_map(|i| (1..=n).map(move |j| format!("q{i}{j}")))
        .collect();
    let (structure_text, command_text) = if structure == Structure::FULL {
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
    };
    ModuleTemplate {
        n,
        structure_text,
        command_text,
        dof,
        modal_names,
        params: s.params.clone(),
        functions,
    }
    .render()
    .expect("module template renders")
}
