//! From expressions to flat Rust: Symbolica's optimising evaluator (Horner schemes and
//! common-subexpression elimination) produces a linear instruction stream, which is written
//! out as `let` statements of plain `f64` arithmetic. Sums and products of many terms are
//! emitted as balanced trees, since closed-form dynamics is latency-bound: a balanced tree of
//! `n` terms has depth `⌈log2 n⌉` instead of `n − 1`.
//!
//! The statements are scalar-generic: every value that depends on the state (`Q`, `Q̇`, the
//! joint trigonometry, a given vector) has the caller's type `S`, every value that depends on
//! parameters and literals alone stays `f64`. A binary node whose left operand is `f64` and
//! right operand `S` is written with its operands swapped (`S + f64`, `S * f64`): IEEE
//! addition and multiplication are commutative, so the `S = f64` instance performs exactly the
//! operations of the instruction stream, in the same tree, bit for bit (checked against the
//! plain `f64` emission it replaced: bit-identical outputs of every function).

use std::collections::HashMap;

use symbolica::evaluate::Slot;
use symbolica::prelude::*;

/// The Rust type of a value in the scalar-generic body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `f64`: a parameter, a literal, or a value computed from those alone.
    Real,
    /// `S`: a value that depends on the state.
    Scalar,
}

impl Kind {
    /// The kind of `a op b`: `S` as soon as one operand is.
    fn of_pair(a: Kind, b: Kind) -> Kind {
        if a == Kind::Scalar || b == Kind::Scalar {
            Kind::Scalar
        } else {
            Kind::Real
        }
    }
}

/// One input of an evaluator: its Symbolica symbol, the Rust expression that reads it, and
/// whether it is a parameter (`f64`) or part of the state (`S`).
pub struct Input {
    pub symbol: Symbol,
    pub rust: String,
    pub kind: Kind,
}

/// Arithmetic operation count of an emitted function.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    pub additions: usize,
    pub multiplications: usize,
    pub divisions: usize,
}

impl OpCount {
    pub fn total(&self) -> usize {
        self.additions + self.multiplications + self.divisions
    }
}

/// The emitted body of one function.
pub struct Body {
    /// Statements over the scalar type `S` (see the module doc), one per line, without
    /// indentation.
    pub lines: Vec<String>,
    pub ops: OpCount,
}

/// Emits `outputs[i] = exprs[i]` as Rust statements over `S`: Symbolica's instruction stream,
/// each instruction one `let` of the kind of its value.
pub fn emit(
    exprs: &[Atom],
    inputs: &[Input],
    outputs: &[String],
    horner_iterations: usize,
) -> Body {
    assert_eq!(exprs.len(), outputs.len());
    let params: Vec<Atom> = inputs.iter().map(|i| Atom::var(i.symbol)).collect();
    let evaluator = Atom::evaluator_multiple(exprs, &params)
        .horner_iterations(horner_iterations)
        .cores(1)
        .build()
        .unwrap_or_else(|e| panic!("evaluator construction failed: {e:?}"))
        .map_coeff(&|c| c.re.to_f64());
    let exported = evaluator.export_instructions();
    let mut lines = Vec::new();
    let mut ops = OpCount::default();
    // The kind of each temporary and output as last written: the evaluator reuses names, and
    // shadowing keeps the code SSA-like, each `let` with the kind of its value.
    let mut kinds: HashMap<String, Kind> = HashMap::new();
    let slot = |s: &Slot, kinds: &HashMap<String, Kind>| -> (String, Kind) {
        match s {
            Slot::Param(i) => (inputs[*i].rust.clone(), inputs[*i].kind),
            Slot::Const(i) => (float_literal(exported.constants[*i]), Kind::Real),
            Slot::Temp(_) | Slot::Out(_) => {
                let name = target(s);
                let kind = *kinds
                    .get(&name)
                    .unwrap_or_else(|| panic!("{name} is read before it is written"));
                (name, kind)
            }
        }
    };
    for instruction in &exported.instructions {
        let (out, value, kind) = match instruction {
            Instruction::Add(out, args, _) => {
                let terms: Vec<(String, Kind)> = args.iter().map(|a| slot(a, &kinds)).collect();
                ops.additions += terms.len() - 1;
                let (value, kind) = balanced(&terms, " + ");
                (out, value, kind)
            }
            Instruction::Mul(out, args, _) => {
                let factors: Vec<(String, Kind)> = args.iter().map(|a| slot(a, &kinds)).collect();
                ops.multiplications += factors.len() - 1;
                let (value, kind) = balanced(&factors, " * ");
                (out, value, kind)
            }
            Instruction::Pow(out, base, exponent, _) => {
                let (b, kind) = slot(base, &kinds);
                let e = *exponent;
                assert!(e != 0, "zero exponent");
                let k = e.unsigned_abs() as usize;
                let (power, _) = balanced(&vec![(b, kind); k], " * ");
                ops.multiplications += k - 1;
                if e < 0 {
                    // `Scalar` has no division: only parameters are ever divided by.
                    assert!(kind == Kind::Real, "division by a state-dependent value");
                    ops.divisions += 1;
                    (out, format!("1.0 / ({power})"), kind)
                } else {
                    (out, power, kind)
                }
            }
            Instruction::Assign(out, value) => {
                let (value, kind) = slot(value, &kinds);
                (out, value, kind)
            }
            other => panic!("instruction {other:?} is not supported by the emitter"),
        };
        let name = target(out);
        lines.push(format!("let {name} = {value};"));
        kinds.insert(name, kind);
    }
    for (i, lvalue) in outputs.iter().enumerate() {
        let name = format!("o{i}");
        match kinds.get(&name) {
            Some(Kind::Scalar) => lines.push(format!("{lvalue} = {name};")),
            Some(Kind::Real) => lines.push(format!("{lvalue} = S::from({name});")),
            None => panic!("output {i} was never written"),
        }
    }
    Body { lines, ops }
}

/// The name of a temporary or an output.
fn target(s: &Slot) -> String {
    match s {
        Slot::Temp(i) => format!("t{i}"),
        Slot::Out(i) => format!("o{i}"),
        other => panic!("instruction writes to {other:?}"),
    }
}

/// A sum or product as a balanced binary tree (pairing neighbours), fully parenthesised, and
/// its kind. A node whose left operand is `f64` and right operand `S` has them swapped, so
/// that every node is `S op S`, `S op f64` or `f64 op f64`.
fn balanced(terms: &[(String, Kind)], op: &str) -> (String, Kind) {
    let join = |(l, lk): (String, Kind), (r, rk): (String, Kind), wrap: bool| {
        let (l, r) = if wrap {
            (format!("({l})"), format!("({r})"))
        } else {
            (l, r)
        };
        let kind = Kind::of_pair(lk, rk);
        if lk == Kind::Real && rk == Kind::Scalar {
            (format!("{r}{op}{l}"), kind)
        } else {
            (format!("{l}{op}{r}"), kind)
        }
    };
    match terms.len() {
        0 => unreachable!("empty sum or product"),
        1 => terms[0].clone(),
        2 => join(terms[0].clone(), terms[1].clone(), false),
        n => {
            let (left, right) = terms.split_at(n.div_ceil(2));
            join(balanced(left, op), balanced(right, op), true)
        }
    }
}

/// An `f64` literal that round-trips exactly.
fn float_literal(value: f64) -> String {
    let text = format!("{value:?}");
    if value < 0.0 {
        format!("({text})")
    } else {
        text
    }
}
