//! From expressions to flat Rust: Symbolica's optimising evaluator (Horner schemes and
//! common-subexpression elimination) produces a linear instruction stream, which is written
//! out as `let` statements of plain `f64` arithmetic. Sums and products of many terms are
//! emitted as balanced trees, since closed-form dynamics is latency-bound: a balanced tree of
//! `n` terms has depth `⌈log2 n⌉` instead of `n − 1`.

use symbolica::evaluate::Slot;
use symbolica::prelude::*;

/// One input of an evaluator: its Symbolica symbol and the Rust expression that reads it.
pub struct Input {
    pub symbol: Symbol,
    pub rust: String,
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
    /// Statements, one per line, without indentation.
    pub lines: Vec<String>,
    pub ops: OpCount,
}

/// Emits `outputs[i] = exprs[i]` as Rust statements.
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
    let slot = |s: &Slot| -> String {
        match s {
            Slot::Param(i) => inputs[*i].rust.clone(),
            Slot::Const(i) => float_literal(exported.constants[*i]),
            Slot::Temp(i) => format!("t{i}"),
            Slot::Out(i) => format!("o{i}"),
        }
    };
    let target = |s: &Slot| -> String {
        match s {
            Slot::Temp(i) => format!("t{i}"),
            Slot::Out(i) => format!("o{i}"),
            other => panic!("instruction writes to {other:?}"),
        }
    };
    let mut assigned = std::collections::HashSet::new();
    let mut bind = |lines: &mut Vec<String>, out: &Slot, value: String| {
        let name = target(out);
        // Temporaries may be reused by the evaluator; shadowing keeps the code SSA-like.
        lines.push(format!("let {name} = {value};"));
        assigned.insert(name);
    };
    for instruction in &exported.instructions {
        match instruction {
            Instruction::Add(out, args, _) => {
                let terms: Vec<String> = args.iter().map(&slot).collect();
                ops.additions += terms.len() - 1;
                bind(&mut lines, out, balanced(&terms, " + "));
            }
            Instruction::Mul(out, args, _) => {
                let factors: Vec<String> = args.iter().map(&slot).collect();
                ops.multiplications += factors.len() - 1;
                bind(&mut lines, out, balanced(&factors, " * "));
            }
            Instruction::Pow(out, base, exponent, _) => {
                let b = slot(base);
                let e = *exponent;
                assert!(e != 0, "zero exponent");
                let k = e.unsigned_abs() as usize;
                let power = if k == 1 {
                    b.clone()
                } else {
                    balanced(&vec![b.clone(); k], " * ")
                };
                ops.multiplications += k - 1;
                if e < 0 {
                    ops.divisions += 1;
                    bind(&mut lines, out, format!("1.0 / ({power})"));
                } else {
                    bind(&mut lines, out, power);
                }
            }
            Instruction::Assign(out, value) => {
                bind(&mut lines, out, slot(value));
            }
            other => panic!("instruction {other:?} is not supported by the emitter"),
        }
    }
    for (i, lvalue) in outputs.iter().enumerate() {
        let name = format!("o{i}");
        if assigned.contains(&name) {
            lines.push(format!("{lvalue} = {name};"));
        } else {
            panic!("output {i} was never written");
        }
    }
    Body { lines, ops }
}

/// A sum or product as a balanced binary tree (pairing neighbours), fully parenthesised.
fn balanced(terms: &[String], op: &str) -> String {
    match terms.len() {
        0 => unreachable!("empty sum or product"),
        1 => terms[0].clone(),
        2 => format!("{}{op}{}", terms[0], terms[1]),
        n => {
            let (left, right) = terms.split_at(n.div_ceil(2));
            format!("({}){op}({})", balanced(left, op), balanced(right, op))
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
