//! What each part of the foreshortened model contributes to the time response against the
//! geometrically exact FE reference (docs/ACCURACY.md, "Time domain"): the paper's bang-bang
//! at 0 and 100 g with Kelvin–Voigt damping `β = 1e-4 s`, on the numeric reference model with
//! every subset of the three parts (`NumericModel::with_parts`): the axial shortening, the
//! second-order joint rotation `E_1`, the quartic curvature strain. Prints a Markdown table of
//! the largest `|Δθ1|`, `|Δθ2|` over `[0, 1]` s in mrad.
//!
//! ```sh
//! cargo run --release -p validate --example foreshortening_parts -- [MODES] [STEP_S] [PRESET]
//! ```
//!
//! Defaults: 2 modes per link, 1 ms, `physical`. About 2 s per run at 2 modes and 1 ms.

use model_spec::{DampingSpec, Experiment, ModalModel, Spec, TipLoadPreset};
use validate::model::numeric::{ForeshorteningParts, NumericModel};
use validate::model::{Arm, ModelMatrices};
use validate::simulate::{simulate, SimulationOptions};
use validate::studies::reference::ReferenceRun;

/// The reference's Kelvin–Voigt damping time, s.
const BETA: f64 = 1e-4;

type Error = Box<dyn std::error::Error>;

/// The largest `[|Δθ1|, |Δθ2|]` over `[0, 1]` s of one run against the reference, rad.
fn distance<const DOF: usize>(
    model: &ModalModel,
    parts: ForeshorteningParts,
    step: f64,
    reference: &ReferenceRun,
) -> Result<[f64; 2], Error> {
    let arm = Arm::new(
        NumericModel::<DOF>::with_parts(model, parts)?,
        ModelMatrices::from_modal(model)?,
    );
    let options = SimulationOptions::new(step, 1.0);
    let run = simulate(
        &arm,
        &Experiment::paper().torque,
        [0.0; DOF],
        [0.0; DOF],
        &options,
    )?;
    let stride = (1e-3 / step).round() as usize;
    let windows =
        reference.distance_to(&ReferenceRun::from_trajectory(model, &run, stride), &[1.0]);
    Ok(windows[0].theta_rad)
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let modes: usize = args.first().map_or(Ok(2), |a| a.parse())?;
    let step: f64 = args.get(1).map_or(Ok(1e-3), |a| a.parse())?;
    let preset = match args.get(2) {
        Some(name) => TipLoadPreset::from_name(name)?,
        None => TipLoadPreset::Physical,
    };
    let subsets: Vec<(&str, ForeshorteningParts)> = (0..8)
        .map(|bits: u8| {
            let parts = ForeshorteningParts {
                shortening: bits & 1 != 0,
                second_order_joint_rotation: bits & 2 != 0,
                curvature_strain: bits & 4 != 0,
            };
            let name = match bits {
                0 => "none (the paper's model)",
                1 => "axial shortening",
                2 => "second-order E_1",
                3 => "shortening + E_1",
                4 => "curvature strain",
                5 => "shortening + curvature",
                6 => "E_1 + curvature",
                _ => "all three (foreshortening = true)",
            };
            (name, parts)
        })
        .collect();
    let mut rows = vec![[0.0; 4]; subsets.len()];
    for (column, grams) in [0u32, 100].into_iter().enumerate() {
        let path = format!(
            "{}/reference/data/fe_bang_bang_{grams}g.csv",
            env!("CARGO_MANIFEST_DIR")
        );
        let reference = ReferenceRun::from_csv_str(&std::fs::read_to_string(path)?)?;
        let spec = Spec::paper()
            .with_modes_per_link(modes)?
            .with_payload_mass(f64::from(grams) * 1e-3)?
            .with_damping(DampingSpec::KelvinVoigt(BETA))?
            .with_tip_loads(preset)
            .with_foreshortening(true);
        let model = ModalModel::new(&spec)?;
        for (row, (_, parts)) in rows.iter_mut().zip(&subsets) {
            let theta = match modes {
                1 => distance::<4>(&model, *parts, step, &reference)?,
                2 => distance::<6>(&model, *parts, step, &reference)?,
                3 => distance::<8>(&model, *parts, step, &reference)?,
                4 => distance::<10>(&model, *parts, step, &reference)?,
                _ => return Err(format!("{modes} modes per link: this study runs 1 to 4").into()),
            };
            row[column] = theta[0];
            row[2 + column] = theta[1];
        }
    }
    println!(
        "{modes} modes per link, {}, step {step} s: max |Δθ| over [0, 1] s, mrad",
        preset.as_str()
    );
    println!("| parts | θ1 at 0 g | θ1 at 100 g | θ2 at 0 g | θ2 at 100 g |");
    println!("|---|---|---|---|---|");
    for ((name, _), row) in subsets.iter().zip(&rows) {
        println!(
            "| {name} | {:.1} | {:.1} | {:.1} | {:.1} |",
            1e3 * row[0],
            1e3 * row[1],
            1e3 * row[2],
            1e3 * row[3]
        );
    }
    Ok(())
}
