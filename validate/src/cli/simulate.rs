//! `flexarm simulate`: one run of an experiment (RK4 at the experiment's step from rest at
//! `Q = 0` under its torque) on the generated closed form or the numeric reference, written
//! as CSV, one row per sample including `t = 0`, every number in Rust's shortest round-trip
//! form (`{:?}`), so the file reads back to the same `f64`s. With `--animate FILE.gif`, also
//! an animated GIF of the run (`validate::figures::animation`); the CSV then goes only to
//! `--out`, if given. With an adaptive `--integrator` the samples stay at `k · step` and what
//! the run cost (steps accepted and rejected, evaluations of `Q̈`) goes to standard error.
//! An experiment's `[shaper]` and `[controller]` shape its torque and
//! close the loop (`validate::control`); `--metrics` prints the run's residual vibration, move
//! time and peak torques, `--json` prints them with the designs as JSON (the CSV then goes
//! only to `--out`).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use model_spec::ModalModel;

use super::{load_experiment, CliResult, IntegratorArgs, ModelArgs};
use validate::control::metrics::RunMetrics;
use validate::control::ControlPlan;
use validate::figures::animation::{write_animation, AnimationOptions, AnimationSummary};
use validate::figures::arm::{ArmGeometry, POINTS_PER_LINK};
use validate::model::generated::MODEL_LINKS;
use validate::model::lti::{LtiAtRest, ModelKind};
use validate::model::{chain_coordinate_names, check_small_deflections, Arm, Dynamics};
use validate::simulate::{simulate, IntegratorStats, SimulationOptions, Trajectory};

/// Which implementation of the equations of motion runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendChoice {
    /// The generated closed form (`generated::modesN`, `generated::modesN_foreshortened`).
    Generated,
    /// The numeric energy-based reference (quadrature and automatic differentiation): every
    /// mode count from 1 to 6 and both kinematics, including those without a generated
    /// module, at about a thousand times the generated code's cost per step.
    Numeric,
}

/// Options of `flexarm simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Experiment file (TOML) [default: model_spec/experiments/paper_payload_sweep.toml if it
    /// exists, else the embedded paper experiment]. Without --payload-kg its first payload
    /// is run.
    #[arg(long, value_name = "FILE")]
    pub experiment: Option<PathBuf>,
    /// Length of the run, s, replacing the experiment's.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// RK4 step, s, replacing the experiment's; with an adaptive --integrator the sampling
    /// step of the record.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub step: Option<f64>,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
    /// Backend of the equations of motion.
    #[arg(long, value_enum, default_value_t = BackendChoice::Generated)]
    pub backend: BackendChoice,
    /// The full equations of motion, or the LTI model about rest (`--backend generated`
    /// only).
    #[arg(long = "model", value_enum, default_value_t = ModelKind::Full)]
    pub linearity: ModelKind,
    /// CSV file to write [default: standard output, unless --animate is given].
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub animation: AnimateArgs,
    /// Print the run's metrics: RMS and peak of the end-point accelerations and tip
    /// deflections over the experiment's [residual] window (default: from the end of the
    /// move to the end of the run), the move time and the peak torques. The CSV then goes
    /// only to --out.
    #[arg(long)]
    pub metrics: bool,
    /// Print the metrics and the shaper and LQR designs as JSON (the CSV then goes only to
    /// --out).
    #[arg(long)]
    pub json: bool,
}

/// The options of the animation.
#[derive(Debug, Args)]
pub struct AnimateArgs {
    /// Write an animated GIF of the run: the deflected links, the hubs, the payload, the tip's
    /// trace, the time and the torques, one frame per 1/fps of simulated time.
    #[arg(long, value_name = "FILE.gif")]
    pub animate: Option<PathBuf>,
    /// Frames per second of the animation, 1 to 50 (GIF delays are whole centiseconds:
    /// playback is in real time when 100/N is whole).
    #[arg(long, value_name = "N", default_value_t = 25, requires = "animate")]
    pub fps: u32,
    /// Draw the modal coordinates multiplied by S (> 0; 1: to scale); the frame says so.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1.0,
        allow_negative_numbers = true,
        requires = "animate"
    )]
    pub scale: f64,
    /// Frame size in px, WIDTHxHEIGHT, each side 160 to 3840.
    #[arg(
        long,
        value_name = "WxH",
        default_value = "720x540",
        value_parser = parse_frame_size,
        requires = "animate"
    )]
    pub size: (u32, u32),
}

/// `WIDTHxHEIGHT` in px.
fn parse_frame_size(text: &str) -> Result<(u32, u32), String> {
    let (width, height) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT in px, e.g. 720x540, got {text:?}"))?;
    let side = |value: &str| {
        value
            .trim()
            .parse::<u32>()
            .map_err(|_| format!("expected WIDTHxHEIGHT in whole px, got {text:?}"))
    };
    Ok((side(width)?, side(height)?))
}

impl AnimateArgs {
    /// The animation's options, checked, and its file, whose directory must exist; `None`
    /// without `--animate`.
    fn checked(
        &self,
    ) -> Result<Option<(&Path, AnimationOptions)>, Box<dyn std::error::Error + Send + Sync>> {
        let Some(path) = self.animate.as_deref() else {
            return Ok(None);
        };
        let options = AnimationOptions {
            fps: self.fps,
            deflection_scale: self.scale,
            size: self.size,
        };
        options.validate()?;
        let directory = match path.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => parent,
            _ => Path::new("."),
        };
        if !directory.is_dir() {
            return Err(format!(
                "cannot create {}: the directory {} does not exist",
                path.display(),
                directory.display()
            )
            .into());
        }
        Ok(Some((path, options)))
    }
}

/// The CSV header of a run of a chain of `links` links with `modes` modes each: `t`,
/// `theta1 … thetaL`, `q11 …`, their rates `d…`, the torques `tau1 … tauL`, the end-point
/// accelerations `a1 … aL` and the energy (two links: the paper's arm).
pub fn chain_csv_header(links: usize, modes: usize) -> String {
    let names: Vec<String> = chain_coordinate_names(links, modes)
        .into_iter()
        .map(|name| name.replace('θ', "theta"))
        .collect();
    let mut columns = vec!["t".to_string()];
    columns.extend(names.iter().cloned());
    columns.extend(names.iter().map(|name| format!("d{name}")));
    columns.extend((1..=links).map(|motor| format!("tau{motor}")));
    columns.extend((1..=links).map(|link| format!("a{link}")));
    columns.push("energy".to_string());
    columns.join(",")
}

/// Writes the run as CSV (see the module doc).
pub fn write_csv<const DOF: usize, const LINKS: usize>(
    out: &mut impl Write,
    trajectory: &Trajectory<DOF, LINKS>,
    modes: usize,
) -> std::io::Result<()> {
    writeln!(out, "{}", chain_csv_header(LINKS, modes))?;
    let mut line = String::new();
    for k in 0..trajectory.len() {
        line.clear();
        use std::fmt::Write as _;
        let _ = write!(line, "{:?}", trajectory.time[k]);
        for value in trajectory.q[k]
            .iter()
            .chain(&trajectory.qd[k])
            .chain(&trajectory.torque[k])
            .chain(&trajectory.tip_acceleration[k])
            .chain(std::iter::once(&trajectory.energy[k]))
        {
            let _ = write!(line, ",{value:?}");
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// [`write_csv`] into the file `path`, errors naming it.
fn write_csv_file<const DOF: usize, const LINKS: usize>(
    path: &Path,
    trajectory: &Trajectory<DOF, LINKS>,
    modes: usize,
) -> Result<(), String> {
    let file = std::fs::File::create(path)
        .map_err(|error| format!("cannot create {}: {error}", path.display()))?;
    let mut out = BufWriter::new(file);
    write_csv(&mut out, trajectory, modes)
        .and_then(|()| out.flush())
        .map_err(|error| format!("cannot write {}: {error}", path.display()))
}

/// [`write_csv`] to standard output.
fn write_csv_stdout<const DOF: usize, const LINKS: usize>(
    trajectory: &Trajectory<DOF, LINKS>,
    modes: usize,
) -> std::io::Result<()> {
    let stdout = std::io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    write_csv(&mut out, trajectory, modes)?;
    out.flush()
}

/// Runs `flexarm simulate`.
pub fn run(args: &SimulateArgs) -> CliResult {
    let animation = args.animation.checked()?;
    let mut experiment = load_experiment(args.experiment.as_deref())?;
    args.integrator.apply(&mut experiment)?;
    let mut spec = args.model.spec()?;
    let payload_kg = match args.model.arm.payload_kg {
        Some(kg) => kg,
        None => experiment.payloads_kg[0],
    };
    spec = spec.with_payload_mass(payload_kg)?;
    let model = ModalModel::new(&spec)?;
    let modes = model.modes_per_link();
    let options = SimulationOptions {
        step: args.step.unwrap_or(experiment.step),
        duration: args.duration.unwrap_or(experiment.duration),
        ..SimulationOptions::of_experiment(&experiment)
    };
    if spec.links.len() != MODEL_LINKS {
        return run_chain(args, &model, &experiment, &options);
    }
    let backend = args.backend;
    let measured = args.metrics || args.json;
    let output = Output {
        csv: args.out.as_deref(),
        csv_to_stdout: args.out.is_none() && animation.is_none() && !measured,
        measured,
        animation: match animation {
            Some((path, options)) => Some(Animation {
                path,
                options,
                geometry: ArmGeometry::new(&model, POINTS_PER_LINK)?,
                title: format!(
                    "M_p = {:.0} g, tip loads {}, {modes} modes per link",
                    payload_kg * 1e3,
                    spec.tip_loads
                ),
                payload: payload_kg > 0.0,
            }),
            None => None,
        },
        modes,
        model: &model,
    };
    if args.linearity == ModelKind::Linearised && backend == BackendChoice::Numeric {
        return Err(
            "--model linearised is built from the generated closed form; \
                    it cannot run with --backend numeric"
                .into(),
        );
    }
    let plan = ControlPlan::new(&spec, &experiment, payload_kg, options)?;
    let (written, animated, metrics) = match (args.linearity, backend) {
        (ModelKind::Linearised, _) => validate::with_arm!(&model, DOF, |arm| {
            let linearised = Arm::new(LtiAtRest::of_arm(&arm), arm.matrices.clone());
            run_and_write(&linearised, &plan, &output)
        })??,
        (ModelKind::Full, BackendChoice::Generated) => {
            validate::with_arm!(&model, DOF, |arm| run_and_write(&arm, &plan, &output))??
        }
        (ModelKind::Full, BackendChoice::Numeric) => {
            validate::with_numeric_arm!(&model, DOF, |arm| run_and_write(&arm, &plan, &output))??
        }
    };
    if let Some(summary) = animated {
        println!(
            "wrote {} frames of {}x{} px, {} cs each ({} bytes) to {}",
            summary.frames,
            args.animation.size.0,
            args.animation.size.1,
            summary.frame_delay_cs,
            summary.bytes,
            summary.path.display()
        );
    }
    if let Some(path) = &args.out {
        let line = format!(
            "wrote {written} samples ({} tip loads, payload {payload_kg} kg, {modes} modes per \
             link, {:?} backend) to {}",
            spec.tip_loads,
            backend,
            path.display()
        );
        // Standard output stays pure JSON under --json.
        if args.json {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }
    if let Some(metrics) = metrics {
        if args.json {
            let report = plan.report(payload_kg, metrics);
            println!("{}", serde_json::to_string(&report)?);
        } else {
            print!("{}", metrics_text(&metrics));
        }
    }
    Ok(())
}

/// `flexarm simulate` for a chain of one, three or four links: the experiment's open-loop
/// torque (one amplitude per motor) on the numeric reference model, which is the route of
/// every structure without a generated module (decision 0017), written as CSV with one column
/// per joint, motor and link ([`chain_csv_header`]). What is built for two links only (the
/// LTI model, shaper and controller, the metrics, the animation) is refused naming it.
fn run_chain(
    args: &SimulateArgs,
    model: &ModalModel,
    experiment: &model_spec::Experiment,
    options: &SimulationOptions,
) -> CliResult {
    let links = model.spec.links.len();
    let refused = |what: &str| -> CliResult {
        Err(format!(
            "{what} cover{} two links so far; a chain of {links} link{} runs open loop and is \
             written as CSV",
            if what.contains(" and ") { "" } else { "s" },
            if links == 1 { "" } else { "s" }
        )
        .into())
    };
    if args.animation.animate.is_some() {
        return refused("--animate");
    }
    if args.metrics || args.json {
        return refused("--metrics and --json");
    }
    if args.linearity == ModelKind::Linearised {
        return refused("--model linearised");
    }
    if experiment.shaper.is_some() || experiment.controller.is_some() {
        return refused("the experiment's [shaper] and [controller]");
    }
    if args.backend == BackendChoice::Generated {
        eprintln!(
            "no generated module covers {links} link{}: running on the numeric reference model \
             (--backend numeric)",
            if links == 1 { "" } else { "s" }
        );
    }
    let modes = model.modes_per_link();
    let written = validate::with_numeric_chain!(model, DOF, LINKS, |arm| {
        run_chain_and_write(&arm, model, experiment, options, args.out.as_deref(), modes)
    })??;
    if let Some(path) = &args.out {
        println!(
            "wrote {written} samples ({links} link{}, {} tip loads, payload {} kg, {modes} modes \
             per link, Numeric backend) to {}",
            if links == 1 { "" } else { "s" },
            model.spec.tip_loads,
            model.spec.payload.mass,
            path.display()
        );
    }
    Ok(())
}

/// A chain's run from rest, written to `out` or standard output; the sample count.
fn run_chain_and_write<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    model: &ModalModel,
    experiment: &model_spec::Experiment,
    options: &SimulationOptions,
    out: Option<&Path>,
    modes: usize,
) -> Result<usize, Box<dyn std::error::Error + Send + Sync>> {
    let trajectory = simulate(arm, &experiment.torque, [0.0; DOF], [0.0; DOF], options)?;
    match out {
        Some(path) => write_csv_file(path, &trajectory, modes)?,
        None => write_csv_stdout(&trajectory, modes)?,
    }
    warn_of_large_deflections(model, &trajectory);
    if options.integrator.is_adaptive() {
        eprintln!("{}", integrator_summary(options, &trajectory.stats));
    }
    Ok(trajectory.len())
}

/// The metrics as lines a person reads.
pub fn metrics_text(metrics: &RunMetrics) -> String {
    let [from, to] = metrics.window_s;
    let (a, v) = (&metrics.end_point_acceleration, &metrics.tip_deflection);
    let move_time = metrics
        .move_time_s
        .map_or("does not end within the run".to_string(), |t| {
            format!("{t:.4} s")
        });
    format!(
        "residual vibration over {from:.4} to {to:.4} s ({} samples):\n  \
         end-point acceleration a1: RMS {:.6e} m/s², peak {:.6e} m/s²\n  \
         end-point acceleration a2: RMS {:.6e} m/s², peak {:.6e} m/s²\n  \
         tip deflection v1(l1): RMS {:.6e} m, peak {:.6e} m\n  \
         tip deflection v2(l2): RMS {:.6e} m, peak {:.6e} m\n\
         move time: {move_time}\n\
         peak torque: τ1 {:.6} N m, τ2 {:.6} N m\n",
        metrics.window_samples,
        a.rms[0],
        a.peak[0],
        a.rms[1],
        a.peak[1],
        v.rms[0],
        v.peak[0],
        v.rms[1],
        v.peak[1],
        metrics.peak_torque_nm[0],
        metrics.peak_torque_nm[1],
    )
}

/// Where a run goes.
struct Output<'a> {
    /// The CSV file, if any.
    csv: Option<&'a Path>,
    /// Write the CSV to standard output.
    csv_to_stdout: bool,
    /// Measure the run (`--metrics`, `--json`).
    measured: bool,
    /// The animation, if any.
    animation: Option<Animation<'a>>,
    /// Modes per link (for the CSV header).
    modes: usize,
    /// The model, for the small-deflection check of the run.
    model: &'a ModalModel,
}

/// An animation to write.
struct Animation<'a> {
    path: &'a Path,
    options: AnimationOptions,
    geometry: ArmGeometry,
    title: String,
    payload: bool,
}

/// What a run wrote: the sample count, the animation, the metrics if asked for.
type Written = (usize, Option<AnimationSummary>, Option<RunMetrics>);

/// Simulates the plan, writes the CSV and the animation, measures the run if asked.
fn run_and_write<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    plan: &ControlPlan,
    output: &Output<'_>,
) -> Result<Written, Box<dyn std::error::Error + Send + Sync>> {
    let trajectory = plan.simulate(arm)?;
    if let Some(path) = output.csv {
        write_csv_file(path, &trajectory, output.modes)?;
    }
    if output.csv_to_stdout {
        write_csv_stdout(&trajectory, output.modes)?;
    }
    let animated = match &output.animation {
        Some(animation) => Some(write_animation(
            animation.path,
            &animation.geometry,
            &trajectory,
            &animation.title,
            animation.payload,
            &animation.options,
        )?),
        None => None,
    };
    warn_of_large_deflections(output.model, &trajectory);
    if plan.options.integrator.is_adaptive() {
        eprintln!("{}", integrator_summary(&plan.options, &trajectory.stats));
    }
    let metrics = if output.measured {
        Some(plan.metrics(&trajectory, output.model)?)
    } else {
        None
    };
    Ok((trajectory.len(), animated, metrics))
}

/// What an adaptive run cost, as `simulate` prints it on standard error.
pub fn integrator_summary(options: &SimulationOptions, stats: &IntegratorStats) -> String {
    format!(
        "{} (rtol {:e}, atol {:e}): {} steps accepted, {} rejected, {} evaluations of Q̈, {} \
         of its Jacobian",
        options.integrator,
        options.tolerances.rtol,
        options.tolerances.atol,
        stats.accepted_steps,
        stats.rejected_steps,
        stats.acceleration_evaluations,
        stats.jacobian_evaluations
    )
}

/// Warns on standard error at the first sample whose tip deflection passes the model's small
/// deflections (`validate::model::SMALL_DEFLECTION_LIMIT`): the run is written, but its
/// numbers beyond that sample are outside what the model describes.
fn warn_of_large_deflections<const DOF: usize, const LINKS: usize>(
    model: &ModalModel,
    trajectory: &Trajectory<DOF, LINKS>,
) {
    let first = trajectory.q.iter().enumerate().find_map(|(k, q)| {
        check_small_deflections(model, q)
            .err()
            .map(|large| (trajectory.time[k], large))
    });
    if let Some((time, large)) = first {
        eprintln!("warning: at t = {time} s {large}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_lists_every_column_for_two_modes() {
        assert_eq!(
            chain_csv_header(2, 2),
            "t,theta1,theta2,q11,q12,q21,q22,dtheta1,dtheta2,dq11,dq12,dq21,dq22,tau1,tau2,a1,a2,energy"
        );
    }

    #[test]
    fn header_grows_with_the_modes() {
        assert_eq!(
            chain_csv_header(2, 3),
            "t,theta1,theta2,q11,q12,q13,q21,q22,q23,dtheta1,dtheta2,dq11,dq12,dq13,dq21,dq22,dq23,\
             tau1,tau2,a1,a2,energy"
        );
    }

    #[test]
    fn a_chain_has_a_column_per_joint_motor_and_link() {
        assert_eq!(
            chain_csv_header(3, 1),
            "t,theta1,theta2,theta3,q11,q21,q31,dtheta1,dtheta2,dtheta3,dq11,dq21,dq31,\
             tau1,tau2,tau3,a1,a2,a3,energy"
        );
        assert_eq!(
            chain_csv_header(1, 2),
            "t,theta1,q11,q12,dtheta1,dq11,dq12,tau1,a1,energy"
        );
    }
}
