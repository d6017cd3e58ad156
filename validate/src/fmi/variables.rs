//! The variables of the arm's FMU, in value-reference order: the one list that both the model
//! description (`super::description`) and the shared library (`fmu/`) read, so that a value
//! reference means the same quantity on both sides. The value reference of a variable is its
//! index in [`variables`].
//!
//! - inputs: the motor torques `tau1`, `tau2` (N m);
//! - parameters, settable before initialisation: the payload `payload_mass`,
//!   `payload_inertia`, the gravitational acceleration `gravity` (along the spec's direction),
//!   the value of the spec's damping law (`damping_sqrt_stiffness_factor`, `damping_ratio` or
//!   `damping_kelvin_voigt`) and the largest internal RK4 step of Co-Simulation `max_step`;
//! - the continuous states `Q` (`theta1`, `theta2`, `q11`, …) and `Q̇` (`dtheta1`, …), with the
//!   CSV's names; `dtheta1` is the derivative of `theta1`, `ddtheta1` that of `dtheta1`;
//! - outputs: `theta1`, `theta2` (states), the tip deflections `v1`, `v2`, the end-point
//!   positions `p2x`, `p2y` (joint 2) and `p3x`, `p3y` (tip) and the transverse end-point
//!   accelerations `a1`, `a2` (Table III); the energy `T + U` is a local variable.

use model_spec::{DampingSpec, Spec};

use crate::model::coordinate_names;

/// The largest internal RK4 step of Co-Simulation unless the `max_step` parameter is set, s:
/// the paper's step.
pub const DEFAULT_MAX_STEP: f64 = 1e-3;

/// What a variable is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Motor torque `τ_i` (index from 0), N m.
    Torque(usize),
    /// A parameter.
    Parameter(Parameter),
    /// `Q_i`.
    Coordinate(usize),
    /// `Q̇_i`.
    Rate(usize),
    /// `Q̈_i`.
    Acceleration(usize),
    /// `v_i(l_i)` of link `i` (from 0), m.
    TipDeflection(usize),
    /// Coordinate `axis` (0: x, 1: y) of `p_2` (`point` 0) or `p_3` (`point` 1), m.
    Position {
        /// 0: `p_2`, 1: `p_3`.
        point: usize,
        /// 0: x, 1: y.
        axis: usize,
    },
    /// `a_i`, the transverse acceleration of link `i`'s end point (from 0), m/s².
    TransverseAcceleration(usize),
    /// `T + U`, J.
    Energy,
}

/// The parameters of the FMU (fixed variability: set before the end of initialisation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    /// `M_p`, kg.
    PayloadMass,
    /// `J_p`, kg m².
    PayloadInertia,
    /// `g`, m/s², along the spec's gravity direction.
    Gravity,
    /// The value of the spec's damping law.
    Damping,
    /// The largest internal RK4 step of Co-Simulation, s.
    MaxStep,
}

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Input,
    Parameter,
    Output,
    Local,
}

impl Causality {
    /// The attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Input => "input",
            Causality::Parameter => "parameter",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// One scalar variable of the model description.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// What it is.
    pub quantity: Quantity,
    /// Its causality; variability is `fixed` for parameters and `continuous` otherwise.
    pub causality: Causality,
    /// Its description.
    pub description: String,
    /// Its SI unit, if any.
    pub unit: Option<&'static str>,
    /// The start value of inputs, parameters and states (`initial="exact"`); `None` for the
    /// calculated variables.
    pub start: Option<f64>,
    /// The value reference of the variable this is the derivative of.
    pub derivative_of: Option<u32>,
}

/// The spec's damping law as the parameter's name and description.
pub fn damping_parameter(
    damping: DampingSpec,
) -> (&'static str, &'static str, Option<&'static str>) {
    match damping {
        DampingSpec::SqrtStiffnessFactor(_) => (
            "damping_sqrt_stiffness_factor",
            "c in d_ij = c sqrt(K_ij), sqrt(kg)",
            None,
        ),
        DampingSpec::Ratio(_) => ("damping_ratio", "damping ratio of every assumed mode", None),
        DampingSpec::KelvinVoigt(_) => (
            "damping_kelvin_voigt",
            "beta in D = beta K (Kelvin-Voigt), s",
            Some("s"),
        ),
    }
}

/// The number of generalised coordinates of the FMU of `spec`, `2 + 2 n` for its `n` modes
/// per link (an FMU holds the two-link closed form, which
/// [`write_fmu`](super::archive::write_fmu) checks first).
pub(crate) fn coordinate_count(spec: &Spec) -> usize {
    2 + 2 * spec.modes_per_link.of_link(0).unwrap_or(0)
}

/// The variables of the FMU of `spec`, in value-reference order (see the module doc).
pub fn variables(spec: &Spec) -> Vec<Variable> {
    let names: Vec<String> = coordinate_names(spec.modes_per_link.of_link(0).unwrap_or(0))
        .into_iter()
        .map(|name| name.replace('θ', "theta"))
        .collect();
    let dof = names.len();
    let mut list = Vec::new();
    let push = |list: &mut Vec<Variable>,
                (name, quantity, causality): (String, Quantity, Causality),
                description: String,
                unit: Option<&'static str>,
                start: Option<f64>,
                derivative_of: Option<u32>| {
        list.push(Variable {
            name,
            quantity,
            causality,
            description,
            unit,
            start,
            derivative_of,
        });
    };
    for motor in 0..2 {
        push(
            &mut list,
            (
                format!("tau{}", motor + 1),
                Quantity::Torque(motor),
                Causality::Input,
            ),
            format!("torque of motor {}", motor + 1),
            Some("N.m"),
            Some(0.0),
            None,
        );
    }
    let (damping_name, damping_description, damping_unit) = damping_parameter(spec.damping);
    let parameters = [
        (
            "payload_mass",
            Parameter::PayloadMass,
            "payload mass M_p at link 2's tip".to_string(),
            Some("kg"),
            spec.payload.mass,
        ),
        (
            "payload_inertia",
            Parameter::PayloadInertia,
            "payload rotary inertia J_p about its centre".to_string(),
            Some("kg.m2"),
            spec.payload.inertia,
        ),
        (
            "gravity",
            Parameter::Gravity,
            format!(
                "gravitational acceleration g along [{}, {}] in the base frame",
                spec.gravity.direction[0], spec.gravity.direction[1]
            ),
            Some("m/s2"),
            spec.gravity.acceleration,
        ),
        (
            damping_name,
            Parameter::Damping,
            damping_description.to_string(),
            damping_unit,
            spec.damping.value(),
        ),
        (
            "max_step",
            Parameter::MaxStep,
            "largest internal RK4 step of Co-Simulation".to_string(),
            Some("s"),
            DEFAULT_MAX_STEP,
        ),
    ];
    for (name, parameter, description, unit, start) in parameters {
        push(
            &mut list,
            (
                name.to_string(),
                Quantity::Parameter(parameter),
                Causality::Parameter,
            ),
            description,
            unit,
            Some(start),
            None,
        );
    }
    let first_coordinate = list.len() as u32;
    let coordinate_unit = |i: usize| if i < 2 { Some("rad") } else { Some("m") };
    let rate_unit = |i: usize| if i < 2 { Some("rad/s") } else { Some("m/s") };
    let acceleration_unit = |i: usize| if i < 2 { Some("rad/s2") } else { Some("m/s2") };
    for (i, name) in names.iter().enumerate() {
        let causality = if i < 2 {
            Causality::Output
        } else {
            Causality::Local
        };
        push(
            &mut list,
            (name.clone(), Quantity::Coordinate(i), causality),
            format!("generalised coordinate {name}"),
            coordinate_unit(i),
            Some(0.0),
            None,
        );
    }
    for (i, name) in names.iter().enumerate() {
        push(
            &mut list,
            (format!("d{name}"), Quantity::Rate(i), Causality::Local),
            format!("rate of {name}"),
            rate_unit(i),
            Some(0.0),
            Some(first_coordinate + i as u32),
        );
    }
    let first_rate = first_coordinate + dof as u32;
    for (i, name) in names.iter().enumerate() {
        push(
            &mut list,
            (
                format!("dd{name}"),
                Quantity::Acceleration(i),
                Causality::Local,
            ),
            format!("acceleration of {name}"),
            acceleration_unit(i),
            None,
            Some(first_rate + i as u32),
        );
    }
    for link in 0..2 {
        push(
            &mut list,
            (
                format!("v{}", link + 1),
                Quantity::TipDeflection(link),
                Causality::Output,
            ),
            format!("transverse tip deflection of link {}", link + 1),
            Some("m"),
            None,
            None,
        );
    }
    for (point, label) in [(0, "joint 2"), (1, "the tip")] {
        for (axis, axis_name) in ["x", "y"].iter().enumerate() {
            push(
                &mut list,
                (
                    format!("p{}{axis_name}", point + 2),
                    Quantity::Position { point, axis },
                    Causality::Output,
                ),
                format!("{axis_name} of {label} in the base frame"),
                Some("m"),
                None,
                None,
            );
        }
    }
    for link in 0..2 {
        push(
            &mut list,
            (
                format!("a{}", link + 1),
                Quantity::TransverseAcceleration(link),
                Causality::Output,
            ),
            format!("transverse acceleration of link {}'s end point", link + 1),
            Some("m/s2"),
            None,
            None,
        );
    }
    push(
        &mut list,
        ("energy".to_string(), Quantity::Energy, Causality::Local),
        "total energy T + U".to_string(),
        Some("J"),
        None,
        None,
    );
    list
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rate_is_the_derivative_of_its_coordinate_and_each_acceleration_of_its_rate() {
        let spec = Spec::paper().with_modes_per_link(3).expect("3 modes");
        let list = variables(&spec);
        let mut states = 0;
        for variable in &list {
            let Some(of) = variable.derivative_of else {
                continue;
            };
            let target = list[of as usize].quantity;
            match variable.quantity {
                Quantity::Rate(i) => assert_eq!(target, Quantity::Coordinate(i)),
                Quantity::Acceleration(i) => assert_eq!(target, Quantity::Rate(i)),
                other => panic!("{other:?} is no derivative"),
            }
            states += 1;
        }
        assert_eq!(states, 2 * 8);
        let names: Vec<&str> = list.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(&names[..2], ["tau1", "tau2"]);
        assert!(names.contains(&"q13") && names.contains(&"ddq23") && names.contains(&"a2"));
    }

    #[test]
    fn the_parameters_start_at_the_spec_values() {
        let spec = Spec::paper().with_payload_mass(0.04).expect("payload");
        let start = |wanted: Parameter| {
            variables(&spec)
                .into_iter()
                .find(|v| v.quantity == Quantity::Parameter(wanted))
                .and_then(|v| v.start)
        };
        assert_eq!(start(Parameter::PayloadMass), Some(0.04));
        assert_eq!(start(Parameter::Damping), Some(0.1));
        assert_eq!(start(Parameter::MaxStep), Some(DEFAULT_MAX_STEP));
    }
}
