//! The Lagrangian derivation of MODEL.md, done symbolically: kinematics (eqs. 1–5), kinetic
//! and strain energy (eqs. 6–14) with the spatial integrals replaced by modal constants, and
//! the Euler–Lagrange terms `M(Q)`, `h = Ṁ Q̇ − ∂T/∂Q`, `f`, `g` (eq. 27), the gravity
//! potential `U_g = −g⃗ · (Σ_i ∫ρ_i r_i dx + M_h2 p_2 + M_p p_3)` and its generalised force
//! `G = ∂U_g/∂Q` (MODEL.md "Gravity"), plus the tip kinematics, and the exact first
//! derivatives of eq. 27 that its linearisation needs ([`AccelerationJacobianTerms`]).
//!
//! Gravity is the one term that depends on θ1: `g⃗ · r = (A(θ1)ᵀ g⃗) · w` for a point `w` in
//! frame 1, so it enters through `c_1`, `s_1` as well.
//!
//! The link kinematics are written in frame 1 (the frame that turns with θ1): the kinetic
//! energy is invariant under the rotation `A(θ1)`, so θ1 drops out of `T` exactly and only
//! `cos θ2`, `sin θ2` remain. A velocity of a point `w` given in frame 1 is `ẇ + θ̇1 S w`
//! with `S = [[0, −1], [1, 0]]`. The joint angles enter through the symbols `c_i = cos θ_i`
//! and `s_i = sin θ_i`; a derivative by θ_i is taken by the chain rule
//! `∂/∂θ_i = −s_i ∂/∂c_i + c_i ∂/∂s_i`, and `s_2² = 1 − c_2²` is used to keep `T` small.

use crate::symbols::{Kinematics, Symbols};
use symbolica::prelude::*;

type Vec2 = [Atom; 2];
type Mat2 = [[Atom; 2]; 2];

fn num(n: i64) -> Atom {
    Atom::num(n)
}

fn mat_vec(m: &Mat2, v: &Vec2) -> Vec2 {
    [
        &(&m[0][0] * &v[0]) + &(&m[0][1] * &v[1]),
        &(&m[1][0] * &v[0]) + &(&m[1][1] * &v[1]),
    ]
}

fn mat_mat(a: &Mat2, b: &Mat2) -> Mat2 {
    let entry = |i: usize, j: usize| &(&a[i][0] * &b[0][j]) + &(&a[i][1] * &b[1][j]);
    [[entry(0, 0), entry(0, 1)], [entry(1, 0), entry(1, 1)]]
}

fn add2(a: &Vec2, b: &Vec2) -> Vec2 {
    [&a[0] + &b[0], &a[1] + &b[1]]
}

fn norm2(v: &Vec2) -> Atom {
    &(&v[0] * &v[0]) + &(&v[1] * &v[1])
}

fn rotation(c: Symbol, s: Symbol) -> Mat2 {
    let (c, s) = (Atom::var(c), Atom::var(s));
    [[c.clone(), -&s], [s, c]]
}

/// The symbolic model: energies and Euler–Lagrange terms, all expanded.
pub struct Derivation {
    /// Kinetic energy `T(Q, Q̇)`.
    pub kinetic_energy: Atom,
    /// Potential energy `U = U_e(q) + U_g(Q)`: strain energy plus gravity potential.
    pub potential_energy: Atom,
    /// Generalised gravity force `G(Q) = ∂U_g/∂Q`.
    pub gravity_terms: Vec<Atom>,
    /// Mass matrix `M(Q)`, row-major upper triangle used (symmetric).
    pub mass_matrix: Vec<Vec<Atom>>,
    /// `f(θ, θ̇)`: `h` at `q = q̇ = 0`.
    pub rigid_terms: Vec<Atom>,
    /// `g = h − f`.
    pub coupling_terms: Vec<Atom>,
    /// Inertial `p_2`, `p_3` as `[[x, y], [x, y]]`.
    pub tip_positions: Vec<Vec2>,
    /// `∂p_i/∂Q_k`: `[tip][axis][k]`.
    pub tip_jacobians: Vec<Vec<Vec<Atom>>>,
    /// `J̇ Q̇` for `p_2`, `p_3`.
    pub tip_velocity_products: Vec<Vec2>,
    /// `T_i e_y` for link 1 and link 2 (not normalised).
    pub normal_directions: Vec<Vec2>,
}

impl Derivation {
    /// The derivation in its steps: kinematics in frame 1 (those of `s.kinematics`), the
    /// energies, the Euler–Lagrange terms, the split of the bias, and the tip kinematics in
    /// the inertial frame.
    pub fn new(s: &Symbols) -> Derivation {
        let arm = Frame1Kinematics::new(s);
        let kinetic_energy = kinetic_energy(s, &arm);
        let gravity = gravity_potential(s, &arm);
        let gravity_terms = (0..s.dof())
            .map(|k| reduce_trig(s, &coordinate_derivative(s, &gravity, k)))
            .collect();
        let potential_energy = (&strain_energy(s) + &gravity).expand();
        let (mass_matrix, bias) = euler_lagrange(s, &kinetic_energy);
        let (rigid_terms, coupling_terms) = split_bias(s, &bias);
        let tip_positions = inertial_tip_positions(s, &arm);
        let tip_jacobians = jacobians(s, &tip_positions);
        let tip_velocity_products = velocity_products(s, &tip_jacobians);
        let normal_directions = normal_directions(s, &arm);
        Derivation {
            kinetic_energy,
            potential_energy,
            gravity_terms,
            mass_matrix,
            rigid_terms,
            coupling_terms,
            tip_positions,
            tip_jacobians,
            tip_velocity_products,
            normal_directions,
        }
    }

    /// The bias `h = f + g`, expanded.
    pub fn bias(&self) -> Vec<Atom> {
        self.rigid_terms
            .iter()
            .zip(&self.coupling_terms)
            .map(|(f, g)| (f + g).expand())
            .collect()
    }
}

/// The state-dependent first derivatives of eq. 27 for its linearisation
/// `M δQ̈ + (∂(M a)/∂Q |_(a = Q̈) + ∂h/∂Q + ∂G/∂Q + K) δQ + (∂h/∂Q̇ + D) δQ̇ = B δτ`, with the
/// acceleration `a` held as the symbols `w`. Taken by Symbolica's `derivative` of the
/// expressions of [`Derivation`] (through `c_i`, `s_i` for the joint angles, then reduced
/// with `s_i² = 1 − c_i²` again).
pub struct AccelerationJacobianTerms {
    /// `∂(M(Q) w + h)_a/∂Q_k`, `[a][k]`.
    pub by_coordinates: Vec<Vec<Atom>>,
    /// `∂h_a/∂Q̇_k`, `[a][k]`.
    pub by_rates: Vec<Vec<Atom>>,
    /// The gravity stiffness `∂G_a/∂Q_k`, `[a][k]`.
    pub gravity_stiffness: Vec<Vec<Atom>>,
}

impl AccelerationJacobianTerms {
    /// The derivatives of `M w + h` by `Q`, of `h` by `Q̇` and of `G` by `Q`, one expression
    /// per entry. `∂G/∂Q` is kept apart from `∂(M w + h)/∂Q` so that the horizontal arm
    /// (`g = 0`, where it vanishes) skips it, as forward dynamics skips `G`.
    pub fn new(s: &Symbols, d: &Derivation, w: &[Symbol]) -> AccelerationJacobianTerms {
        let dof = s.dof();
        let bias = d.bias();
        let generalised_inertia_and_bias: Vec<Atom> = d
            .mass_matrix
            .iter()
            .zip(&bias)
            .map(|(row, h)| {
                let inertia = sum(row.iter().zip(w).map(|(m, &w)| m * &Atom::var(w)));
                (&inertia + h).expand()
            })
            .collect();
        let by_coordinate = |e: &Atom, k: usize| {
            if k < 2 {
                reduce_trig(s, &coordinate_derivative(s, e, k))
            } else {
                coordinate_derivative(s, e, k).expand()
            }
        };
        let jacobian = |rows: &[Atom]| -> Vec<Vec<Atom>> {
            rows.iter()
                .map(|e| (0..dof).map(|k| by_coordinate(e, k)).collect())
                .collect()
        };
        AccelerationJacobianTerms {
            by_coordinates: jacobian(&generalised_inertia_and_bias),
            by_rates: bias
                .iter()
                .map(|h| (0..dof).map(|k| h.derivative(s.qd[k]).expand()).collect())
                .collect(),
            gravity_stiffness: jacobian(&d.gravity_terms),
        }
    }
}

/// The arm's points in frame 1 (eqs. 1–5), as functions of the spatial coordinate `x` where
/// they lie on a link. With [`Kinematics::Foreshortened`] a point of link i lies at
/// `x + u_i(x)` along it, with `u_i(x) = −½ Σ_jk q_ij q_ik Ψ_i,jk(x)`, and `E_1` is the
/// rotation by the tip slope to second order.
struct Frame1Kinematics {
    /// A point of link 1: `w_1 = [x + u_1(x), v_1(x)]` (`u_1 = 0` for the paper's kinematics).
    link1: Vec2,
    /// `T_2` in frame 1: `R = E_1 A(θ2)` with `E_1 = [[1, −s], [s, 1]]` (paper) or
    /// `[[1 − s²/2, −s], [s, 1 − s²/2]]` (foreshortened), `s = v_1'(l_1)`.
    link2_rotation: Mat2,
    /// A point of link 2: `p_2 + R [x + u_2(x), v_2(x)]`.
    link2: Vec2,
    /// Joint 2, `p_2 = [l_1 + u_1(l_1), v_1(l_1)]`.
    joint2: Vec2,
    /// The tip, `p_3 = p_2 + R [l_2 + u_2(l_2), v_2(l_2)]`.
    tip: Vec2,
}

impl Frame1Kinematics {
    fn new(s: &Symbols) -> Frame1Kinematics {
        let x = Atom::var(s.x);
        let slope = modal_sum(s, 1, &s.q, "slope");
        let (link1, e1, joint2, link2_local, tip_local) = match s.kinematics {
            Kinematics::Paper => (
                [x.clone(), deflection(s, 1)],
                [[num(1), -&slope], [slope.clone(), num(1)]],
                [s.p("l1"), modal_sum(s, 1, &s.q, "tip")],
                [x, deflection(s, 2)],
                [s.p("l2"), modal_sum(s, 2, &s.q, "tip")],
            ),
            Kinematics::Foreshortened => {
                let cosine = &num(1) - &(&(&slope * &slope) / &num(2));
                (
                    [&x + &axial_shortening(s, 1), deflection(s, 1)],
                    [[cosine.clone(), -&slope], [slope.clone(), cosine]],
                    [
                        &s.p("l1") + &tip_shortening(s, 1),
                        modal_sum(s, 1, &s.q, "tip"),
                    ],
                    [&x + &axial_shortening(s, 2), deflection(s, 2)],
                    [
                        &s.p("l2") + &tip_shortening(s, 2),
                        modal_sum(s, 2, &s.q, "tip"),
                    ],
                )
            }
        };
        let link2_rotation = mat_mat(&e1, &rotation(s.c2, s.s2));
        let link2 = add2(&joint2, &mat_vec(&link2_rotation, &link2_local));
        let tip = add2(&joint2, &mat_vec(&link2_rotation, &tip_local));
        Frame1Kinematics {
            link1,
            link2_rotation,
            link2,
            joint2,
            tip,
        }
    }
}

/// `−½ Σ_jk q_ij q_ik c_jk` over the modes of link `i` (1-based) for a symmetric `c`, from its
/// distinct entries `j ≤ k`: `−½ c_jj q_ij²` on the diagonal, `−c_jk q_ij q_ik` off it.
fn shortening(s: &Symbols, i: usize, entry: impl Fn(usize, usize) -> Atom) -> Atom {
    let q = |j: usize| Atom::var(s.q[s.modal_index(i, j)]);
    sum(crate::symbols::pairs(s.n).into_iter().map(|(j, k)| {
        let product = &(&q(j) * &q(k)) * &entry(j, k);
        if j == k {
            -&(&product / &num(2))
        } else {
            -&product
        }
    }))
}

/// `u_i(x) = −½ Σ_jk q_ij q_ik Ψ_i,jk(x)`, with the values `Ψ_i,jk(x)` as integrand symbols.
fn axial_shortening(s: &Symbols, i: usize) -> Atom {
    let functions = &s.foreshortening[i - 1];
    shortening(s, i, |j, k| {
        let (_, symbol) = functions
            .iter()
            .find(|(pair, _)| *pair == (j, k))
            .expect("a foreshortening function per pair");
        Atom::var(*symbol)
    })
}

/// `u_i(l_i) = −½ Σ_jk q_ij q_ik Ψ_i,jk(l_i)`, with the tip values as parameters.
fn tip_shortening(s: &Symbols, i: usize) -> Atom {
    shortening(s, i, |j, k| s.p(&format!("ftip{i}{j}{k}")))
}

/// `Σ terms`, folded from zero.
fn sum(terms: impl IntoIterator<Item = Atom>) -> Atom {
    terms.into_iter().fold(num(0), |acc, t| &acc + &t)
}

/// The deflection `v_i(x) = Σ_j φ_ij(x) q_ij` of link `i` (1-based).
fn deflection(s: &Symbols, i: usize) -> Atom {
    sum((1..=s.n).map(|j| &Atom::var(s.shape[i - 1][j - 1]) * &Atom::var(s.q[s.modal_index(i, j)])))
}

/// `Σ_j c_ij z_ij` over the modes of link `i`, with the tip constants `c = tip` (`φ_ij(l_i)`)
/// or `slope` (`φ_ij'(l_i)`) and `z` the modal coordinates (`s.q`) or their rates (`s.qd`).
fn modal_sum(s: &Symbols, i: usize, z: &[Symbol], constant: &str) -> Atom {
    sum((1..=s.n).map(|j| &s.p(&format!("{constant}{i}{j}")) * &Atom::var(z[s.modal_index(i, j)])))
}

/// Time derivative of a frame-1 expression in the coordinates (θ2 through c2, s2).
fn time_derivative(s: &Symbols, e: &Atom) -> Atom {
    let mut out = num(0);
    for k in 2..s.dof() {
        out = &out + &(&e.derivative(s.q[k]) * &Atom::var(s.qd[k]));
    }
    out = &out + &(&theta_derivative(e, s.c2, s.s2) * &Atom::var(s.qd[1]));
    out = &out + &(&theta_derivative(e, s.c1, s.s1) * &Atom::var(s.qd[0]));
    out
}

/// Inertial velocity of a frame-1 point, in frame 1: `ẇ + θ̇1 S w`.
fn frame1_velocity(s: &Symbols, w: &Vec2) -> Vec2 {
    let dth1 = Atom::var(s.qd[0]);
    let wd = [time_derivative(s, &w[0]), time_derivative(s, &w[1])];
    [&wd[0] - &(&dth1 * &w[1]), &wd[1] + &(&dth1 * &w[0])]
}

/// `∂e/∂Q_k`, by the chain rule through `c_i`, `s_i` for the joint angles.
fn coordinate_derivative(s: &Symbols, e: &Atom, k: usize) -> Atom {
    match k {
        0 => theta_derivative(e, s.c1, s.s1),
        1 => theta_derivative(e, s.c2, s.s2),
        _ => e.derivative(s.q[k]),
    }
}

/// `T` (eqs. 6–13): the links' `½ ∫ρ |ṙ|² dx` through modal constants, the hubs, motor 2
/// at joint 2 and the payload at the tip, with `sin²θ` reduced.
fn kinetic_energy(s: &Symbols, arm: &Frame1Kinematics) -> Atom {
    let dth1 = Atom::var(s.qd[0]);
    let dth2 = Atom::var(s.qd[1]);
    let half = |e: Atom| &e / &num(2);
    let t_link1 = integrate_link(s, 1, &half(norm2(&frame1_velocity(s, &arm.link1))));
    let t_link2 = integrate_link(s, 2, &half(norm2(&frame1_velocity(s, &arm.link2))));
    // Angular velocities of the hub of motor 2 (ω2) and of the payload (ω3).
    let omega2 = &(&dth1 + &modal_sum(s, 1, &s.qd, "slope")) + &dth2;
    let omega3 = &omega2 + &modal_sum(s, 2, &s.qd, "slope");
    let t_hubs = &(&half(&(&s.p("jh1") * &dth1) * &dth1)
        + &half(&s.p("mh2") * &norm2(&frame1_velocity(s, &arm.joint2))))
        + &half(&(&s.p("jh2") * &omega2) * &omega2);
    let t_payload = &half(&s.p("mp") * &norm2(&frame1_velocity(s, &arm.tip)))
        + &half(&(&s.p("jp") * &omega3) * &omega3);
    reduce_trig(s, &(&(&t_link1 + &t_link2) + &(&t_hubs + &t_payload)))
}

/// `U_e = ½ Σ_i Σ_jk K_i,jk q_ij q_ik` (eq. 14).
fn strain_energy(s: &Symbols) -> Atom {
    let q = |i: usize, j: usize| Atom::var(s.q[s.modal_index(i, j)]);
    let mut potential_energy = num(0);
    for i in 1..=2 {
        for j in 1..=s.n {
            for k in 1..=s.n {
                let (lo, hi) = (j.min(k), j.max(k));
                potential_energy =
                    &potential_energy + &(&(&s.p(&format!("k{i}{lo}{hi}")) * &q(i, j)) * &q(i, k));
            }
        }
    }
    (&potential_energy / &num(2)).expand()
}

/// `U_g = −g⃗ · (Σ_i ∫ρ_i r_i dx + M_h2 p_2 + M_p p_3)` (MODEL.md "Gravity"): the links
/// through their modal constants (the integrand is linear in `x` and `φ_ij(x)`), motor 2 at
/// joint 2 and the payload at the tip. Hub 1 sits at the base, `p_1 = 0`, and adds nothing.
/// In frame 1, `g⃗ · r = (A(θ1)ᵀ g⃗) · w`.
fn gravity_potential(s: &Symbols, arm: &Frame1Kinematics) -> Atom {
    let (gx, gy) = (s.p("gx"), s.p("gy"));
    let (c1, s1) = (Atom::var(s.c1), Atom::var(s.s1));
    let gravity_in_frame1 = [&(&c1 * &gx) + &(&s1 * &gy), &(&c1 * &gy) - &(&s1 * &gx)];
    let dot = |w: &Vec2| &(&gravity_in_frame1[0] * &w[0]) + &(&gravity_in_frame1[1] * &w[1]);
    let links = &integrate_link(s, 1, &dot(&arm.link1)) + &integrate_link(s, 2, &dot(&arm.link2));
    let bodies = &(&s.p("mh2") * &dot(&arm.joint2)) + &(&s.p("mp") * &dot(&arm.tip));
    (-&(&links + &bodies)).expand()
}

/// `M_ab = ∂²T/∂Q̇_a∂Q̇_b` and the bias `h_a = Σ_k ∂(∂T/∂Q̇_a)/∂Q_k Q̇_k − ∂T/∂Q_a`
/// (eq. 26 less `M Q̈`).
fn euler_lagrange(s: &Symbols, kinetic_energy: &Atom) -> (Vec<Vec<Atom>>, Vec<Atom>) {
    let dof = s.dof();
    let momenta: Vec<Atom> = (0..dof)
        .map(|a| kinetic_energy.derivative(s.qd[a]).expand())
        .collect();
    let mass_matrix: Vec<Vec<Atom>> = (0..dof)
        .map(|a| {
            (0..dof)
                .map(|b| momenta[a].derivative(s.qd[b]).expand())
                .collect()
        })
        .collect();
    let bias: Vec<Atom> = (0..dof)
        .map(|a| {
            let mut h = num(0);
            for k in 0..dof {
                h = &h + &(&coordinate_derivative(s, &momenta[a], k) * &Atom::var(s.qd[k]));
            }
            reduce_trig(s, &(&h - &coordinate_derivative(s, kinetic_energy, a)))
        })
        .collect();
    (mass_matrix, bias)
}

/// `h = f + g`: the rigid terms `f` are `h` at `q = q̇ = 0`, the coupling terms `g = h − f`.
fn split_bias(s: &Symbols, bias: &[Atom]) -> (Vec<Atom>, Vec<Atom>) {
    let rigid: Vec<Atom> = bias
        .iter()
        .map(|h| {
            let mut f = h.clone();
            for k in 2..s.dof() {
                f = f
                    .replace(Atom::var(s.q[k]).to_pattern())
                    .with(num(0).to_pattern());
                f = f
                    .replace(Atom::var(s.qd[k]).to_pattern())
                    .with(num(0).to_pattern());
            }
            f.expand()
        })
        .collect();
    let coupling: Vec<Atom> = bias
        .iter()
        .zip(&rigid)
        .map(|(h, f)| (h - f).expand())
        .collect();
    (rigid, coupling)
}

/// Joint 2 and the tip in the inertial frame: `P = A(θ1) p`.
fn inertial_tip_positions(s: &Symbols, arm: &Frame1Kinematics) -> Vec<Vec2> {
    let a1 = rotation(s.c1, s.s1);
    [&arm.joint2, &arm.tip]
        .iter()
        .map(|p| mat_vec(&a1, p).map(|e| e.expand()))
        .collect()
}

/// `J_i = ∂P_i/∂Q`: `[point][axis][k]`.
fn jacobians(s: &Symbols, points: &[Vec2]) -> Vec<Vec<Vec<Atom>>> {
    points
        .iter()
        .map(|p| {
            p.iter()
                .map(|e| {
                    (0..s.dof())
                        .map(|k| coordinate_derivative(s, e, k).expand())
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// `J̇ Q̇ = Σ_k ∂(J Q̇)/∂Q_k Q̇_k` of each point.
fn velocity_products(s: &Symbols, jacobians: &[Vec<Vec<Atom>>]) -> Vec<Vec2> {
    let dof = s.dof();
    let qd = |k: usize| Atom::var(s.qd[k]);
    jacobians
        .iter()
        .map(|jac| {
            [0, 1].map(|axis| {
                let velocity = sum((0..dof).map(|k| &jac[axis][k] * &qd(k)));
                sum((0..dof).map(|k| &coordinate_derivative(s, &velocity, k) * &qd(k))).expand()
            })
        })
        .collect()
}

/// `T_i e_y` of link 1 and link 2 in the inertial frame (not normalised).
fn normal_directions(s: &Symbols, arm: &Frame1Kinematics) -> Vec<Vec2> {
    let a1 = rotation(s.c1, s.s1);
    let ey = [num(0), num(1)];
    let n1 = mat_vec(&a1, &ey).map(|e| e.expand());
    let n2 = mat_vec(&a1, &mat_vec(&arm.link2_rotation, &ey)).map(|e| e.expand());
    vec![n1, n2]
}

/// `∂e/∂θ = −sin θ ∂e/∂c + cos θ ∂e/∂s` for an expression in `c = cos θ`, `s = sin θ`.
fn theta_derivative(e: &Atom, c: Symbol, s: Symbol) -> Atom {
    &(&e.derivative(s) * &Atom::var(c)) - &(&e.derivative(c) * &Atom::var(s))
}

/// Expands and applies `sin²θ_i = 1 − cos²θ_i` until no `s_i^k` with `k ≥ 2` is left.
fn reduce_trig(s: &Symbols, e: &Atom) -> Atom {
    let mut out = e.expand();
    for (c, sn) in [(s.c1, s.s1), (s.c2, s.s2)] {
        let pattern = Atom::var(sn).pow(num(2));
        let identity = &num(1) - &Atom::var(c).pow(num(2));
        // Degree in (c, s) is at most 4 here, so two passes reach s^0 or s^1.
        for _ in 0..3 {
            out = out
                .replace(pattern.to_pattern())
                .with(identity.to_pattern())
                .expand();
        }
    }
    out
}

/// `∫₀^l ρ_i (integrand) dx` for an integrand that is a polynomial of degree at most two in `x`
/// and the mode-shape values `φ_ij(x)` (and, foreshortened, the values `Ψ_i,jk(x)`): each
/// spatial monomial becomes its modal constant (1 → m_i, x → ∫ρx, x² → ∫ρx², φ_j → ∫ρφ_j,
/// xφ_j → ∫ρxφ_j, φ_jφ_k → ∫ρφ_jφ_k; Ψ_jk → ∫ρΨ_jk, xΨ_jk → ∫ρxΨ_jk, φ_lΨ_jk → ∫ρφ_lΨ_jk,
/// Ψ_jkΨ_lm → ∫ρΨ_jkΨ_lm).
fn integrate_link(s: &Symbols, link: usize, integrand: &Atom) -> Atom {
    let table = spatial_constants(s, link);
    let mut spatial: Vec<Atom> = vec![Atom::var(s.x)];
    spatial.extend(s.shape[link - 1].iter().map(|&p| Atom::var(p)));
    spatial.extend(
        s.foreshortening[link - 1]
            .iter()
            .map(|&(_, p)| Atom::var(p)),
    );
    let expanded = integrand.expand();
    let mut total = num(0);
    for (monomial, coefficient) in expanded.coefficient_list::<u8>(&spatial) {
        let constant = table
            .iter()
            .find(|(m, _)| *m == monomial)
            .map(|(_, constant)| constant.clone())
            .unwrap_or_else(|| {
                panic!("link {link}: spatial monomial {monomial} has no modal constant")
            });
        total = &total + &(&coefficient * &constant);
    }
    total.expand()
}

/// Every spatial monomial of a link integrand with its modal constant (see
/// [`integrate_link`]), the paper's first and in the same order as before foreshortening.
fn spatial_constants(s: &Symbols, link: usize) -> Vec<(Atom, Atom)> {
    let n = s.n;
    let x = Atom::var(s.x);
    let mut table = vec![
        (num(1), s.p(&format!("m{link}"))),
        (x.clone(), s.p(&format!("sx{link}"))),
        (x.pow(num(2)), s.p(&format!("sxx{link}"))),
    ];
    for j in 1..=n {
        let pj = Atom::var(s.shape[link - 1][j - 1]);
        table.push((pj.clone(), s.p(&format!("a{link}{j}"))));
        table.push((&x * &pj, s.p(&format!("b{link}{j}"))));
        for k in j..=n {
            let pk = Atom::var(s.shape[link - 1][k - 1]);
            table.push((&pj * &pk, s.p(&format!("e{link}{j}{k}"))));
        }
    }
    let functions = &s.foreshortening[link - 1];
    for (a, &((j, k), psi)) in functions.iter().enumerate() {
        let psi = Atom::var(psi);
        table.push((psi.clone(), s.p(&format!("fi{link}{j}{k}"))));
        table.push((&x * &psi, s.p(&format!("fx{link}{j}{k}"))));
        for l in 1..=n {
            let pl = Atom::var(s.shape[link - 1][l - 1]);
            table.push((&pl * &psi, s.p(&format!("fp{link}{l}{j}{k}"))));
        }
        for &((l, m), other) in &functions[a..] {
            table.push((
                &psi * &Atom::var(other),
                s.p(&format!("ff{link}{j}{k}{l}{m}")),
            ));
        }
    }
    table
}
