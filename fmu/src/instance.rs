//! One instance of the FMU: the arm of the archive's spec with its parameters, the state
//! `x = [Q; Q̇]`, the held torques, the time and the FMI 2.0 state machine (which calls are
//! allowed in which mode). Every operation returns `Result<_, FmuError>`; the exported
//! functions log the error and return `fmi2Error`. Quantities that depend on `Q̈` (the
//! accelerations, `a1`, `a2`, the energy's kinetic part uses `M`) are evaluated when read and
//! kept until the state, the input or a parameter changes.

use model_spec::{DampingSpec, GravitySpec, Spec};
use validate::dynamics::DynamicsError;
use validate::fmi::variables::{
    variables, Causality, Parameter, Quantity, Variable, DEFAULT_MAX_STEP,
};
use validate::linear::state_space::{LinearisationError, Output, StateSpace};

use crate::plant::{plant, Outputs, Plant, PlantError};

/// The interface an instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

/// The states of the FMI 2.0 state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Instantiated,
    Initialization,
    Event,
    ContinuousTime,
    StepComplete,
    Terminated,
    Error,
}

impl Mode {
    /// The state's name as the standard writes it.
    fn name(self) -> &'static str {
        match self {
            Mode::Instantiated => "Instantiated",
            Mode::Initialization => "Initialization Mode",
            Mode::Event => "Event Mode",
            Mode::ContinuousTime => "Continuous-Time Mode",
            Mode::StepComplete => "Step Complete",
            Mode::Terminated => "Terminated",
            Mode::Error => "Error",
        }
    }
}

/// Why a call failed; the message is what the host's logger receives.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    #[error("{function} is not allowed in the state {}", .mode.name())]
    WrongState { function: &'static str, mode: Mode },
    #[error("{function} belongs to {needs}, and this instance was created for {}", interface_name(*.interface))]
    WrongInterface {
        function: &'static str,
        needs: &'static str,
        interface: Interface,
    },
    #[error("{function}: the argument {argument} is a null pointer")]
    NullPointer {
        function: &'static str,
        argument: &'static str,
    },
    #[error("{function}: no {kind} variable has the value reference {reference}")]
    UnknownReference {
        function: &'static str,
        kind: &'static str,
        reference: u32,
    },
    #[error("{function}: {name} (value reference {reference}) cannot be set{reason}")]
    NotSettable {
        function: &'static str,
        name: String,
        reference: u32,
        reason: &'static str,
    },
    #[error("{function}: {name} = {value} is invalid: {reason}")]
    InvalidValue {
        function: &'static str,
        name: String,
        value: f64,
        reason: String,
    },
    #[error("{function}: expected {expected} {what}, got {found}")]
    WrongCount {
        function: &'static str,
        what: &'static str,
        expected: usize,
        found: usize,
    },
    #[error("{function}: {message}")]
    Argument {
        function: &'static str,
        message: String,
    },
    #[error("{function} is not supported by this FMU ({reason})")]
    Unsupported {
        function: &'static str,
        reason: &'static str,
    },
    #[error("the equations of motion failed at t = {time} s: {source}")]
    Dynamics { time: f64, source: DynamicsError },
    #[error("fmi2GetDirectionalDerivative: the linearisation failed at t = {time} s: {source}")]
    Linearisation {
        time: f64,
        source: LinearisationError,
    },
    #[error("fmi2GetDirectionalDerivative: {name} (value reference {reference}) is not {role}")]
    NotDifferentiable {
        name: String,
        reference: u32,
        role: &'static str,
    },
    #[error("the arm cannot be built: {0}")]
    Plant(#[from] PlantError),
}

fn interface_name(interface: Interface) -> &'static str {
    match interface {
        Interface::ModelExchange => "Model Exchange",
        Interface::CoSimulation => "Co-Simulation",
    }
}

/// The values of the parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Parameters {
    payload_mass: f64,
    payload_inertia: f64,
    gravity: f64,
    damping: f64,
    max_step: f64,
}

impl Parameters {
    /// The spec's values and the default largest step.
    fn of(spec: &Spec) -> Parameters {
        Parameters {
            payload_mass: spec.payload.mass,
            payload_inertia: spec.payload.inertia,
            gravity: spec.gravity.acceleration,
            damping: spec.damping.value(),
            max_step: DEFAULT_MAX_STEP,
        }
    }

    /// `spec` with these values, validated.
    fn apply(&self, spec: &Spec) -> Result<Spec, model_spec::SpecError> {
        let mut out = spec.with_payload_mass(self.payload_mass)?;
        out.payload.inertia = self.payload_inertia;
        out = out.with_gravity(GravitySpec {
            acceleration: self.gravity,
            ..spec.gravity
        })?;
        let damping = match spec.damping {
            DampingSpec::SqrtStiffnessFactor(_) => DampingSpec::SqrtStiffnessFactor(self.damping),
            DampingSpec::Ratio(_) => DampingSpec::Ratio(self.damping),
            DampingSpec::KelvinVoigt(_) => DampingSpec::KelvinVoigt(self.damping),
        };
        out.with_damping(damping)
    }

    fn get(&self, parameter: Parameter) -> f64 {
        match parameter {
            Parameter::PayloadMass => self.payload_mass,
            Parameter::PayloadInertia => self.payload_inertia,
            Parameter::Gravity => self.gravity,
            Parameter::Damping => self.damping,
            Parameter::MaxStep => self.max_step,
        }
    }

    fn set(&mut self, parameter: Parameter, value: f64) {
        match parameter {
            Parameter::PayloadMass => self.payload_mass = value,
            Parameter::PayloadInertia => self.payload_inertia = value,
            Parameter::Gravity => self.gravity = value,
            Parameter::Damping => self.damping = value,
            Parameter::MaxStep => self.max_step = value,
        }
    }
}

/// `Q̈` and the outputs at the current state, input and parameters.
struct Evaluation {
    qdd: Vec<f64>,
    outputs: Outputs,
}

/// One instance (see the module doc).
pub struct Instance {
    /// The instance name, for the log.
    pub name: String,
    pub interface: Interface,
    pub mode: Mode,
    /// Whether debug messages go to the log (errors always do).
    pub logging_on: bool,
    /// The spec of the archive, as exported.
    spec: Spec,
    variables: Vec<Variable>,
    parameters: Parameters,
    plant: Box<dyn Plant>,
    time: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: [f64; 2],
    evaluation: Option<Evaluation>,
    /// The linearisation at the current state, input and parameters, once asked for.
    linearisation: Option<StateSpace>,
}

/// A column of the linearisation: a state `x_k` or an input `τ_j`.
#[derive(Clone, Copy)]
enum Known {
    State(usize),
    Input(usize),
}

impl Instance {
    /// The instance of `spec` for `interface`, in the state Instantiated, at rest.
    pub fn new(
        name: String,
        interface: Interface,
        spec: Spec,
        logging_on: bool,
    ) -> Result<Instance, FmuError> {
        let plant = plant(&spec)?;
        let dof = plant.dof();
        Ok(Instance {
            name,
            interface,
            mode: Mode::Instantiated,
            logging_on,
            variables: variables(&spec),
            parameters: Parameters::of(&spec),
            spec,
            plant,
            time: 0.0,
            q: vec![0.0; dof],
            qd: vec![0.0; dof],
            tau: [0.0; 2],
            evaluation: None,
            linearisation: None,
        })
    }

    /// `fmi2Reset`: back to Instantiated with the start values, the plant of the spec.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        let fresh = Instance::new(
            self.name.clone(),
            self.interface,
            self.spec.clone(),
            self.logging_on,
        )?;
        *self = fresh;
        Ok(())
    }

    /// The number of continuous states, `2 DOF`.
    pub fn state_count(&self) -> usize {
        2 * self.q.len()
    }

    /// An error unless the instance is in one of `modes`.
    pub fn require(&self, function: &'static str, modes: &[Mode]) -> Result<(), FmuError> {
        if modes.contains(&self.mode) {
            Ok(())
        } else {
            Err(FmuError::WrongState {
                function,
                mode: self.mode,
            })
        }
    }

    /// An error unless the instance was created for `interface`.
    pub fn require_interface(
        &self,
        function: &'static str,
        interface: Interface,
    ) -> Result<(), FmuError> {
        if self.interface == interface {
            Ok(())
        } else {
            Err(FmuError::WrongInterface {
                function,
                needs: interface_name(interface),
                interface: self.interface,
            })
        }
    }

    /// The variable of value reference `reference`.
    fn variable(&self, function: &'static str, reference: u32) -> Result<&Variable, FmuError> {
        self.variables
            .get(reference as usize)
            .ok_or(FmuError::UnknownReference {
                function,
                kind: "Real",
                reference,
            })
    }

    /// Empties the caches: the state, the input or a parameter changed.
    fn forget(&mut self) {
        self.evaluation = None;
        self.linearisation = None;
    }

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = (∂ unknowns / ∂ knowns) dv_known` at the
    /// current state and input, the unknowns among the state derivatives (`dtheta1`, …,
    /// `ddtheta1`, …) and the outputs, the knowns among the states and the inputs.
    pub fn directional_derivative(
        &mut self,
        (unknowns, knowns): (&[u32], &[u32]),
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), FmuError> {
        const FUNCTION: &str = "fmi2GetDirectionalDerivative";
        let dof = self.q.len();
        let modes = (dof - 2) / 2;
        let columns: Vec<Known> = knowns
            .iter()
            .map(|&reference| {
                let variable = self.variable(FUNCTION, reference)?;
                match variable.quantity {
                    Quantity::Coordinate(k) => Ok(Known::State(k)),
                    Quantity::Rate(k) => Ok(Known::State(dof + k)),
                    Quantity::Torque(j) => Ok(Known::Input(j)),
                    _ => Err(FmuError::NotDifferentiable {
                        name: variable.name.clone(),
                        reference,
                        role: "a state or an input (a known of the directional derivative)",
                    }),
                }
            })
            .collect::<Result<_, _>>()?;
        // Each unknown as (is a row of [A B], row index) or (a row of [C D], row index).
        let outputs = Output::all(2, modes);
        let output_row = |output: Output| {
            outputs
                .iter()
                .position(|o| *o == output)
                .expect("Output::all lists every output")
        };
        let rows: Vec<(bool, usize)> = unknowns
            .iter()
            .map(|&reference| {
                let variable = self.variable(FUNCTION, reference)?;
                match variable.quantity {
                    Quantity::Rate(i) => Ok((true, i)),
                    Quantity::Acceleration(i) => Ok((true, dof + i)),
                    Quantity::Coordinate(i) if i < 2 => Ok((false, output_row(Output::JointAngle { joint: i }))),
                    Quantity::TipDeflection(link) => Ok((false, output_row(Output::TipDeflection { link }))),
                    Quantity::Position { point, axis } => Ok((false, output_row(Output::EndPoint { point, axis }))),
                    Quantity::TransverseAcceleration(link) => Ok((false, output_row(Output::TransverseAcceleration { link }))),
                    _ => Err(FmuError::NotDifferentiable {
                        name: variable.name.clone(),
                        reference,
                        role: "a state derivative or an output (an unknown of the directional derivative)",
                    }),
                }
            })
            .collect::<Result<_, _>>()?;
        if self.linearisation.is_none() {
            let linearisation = self
                .plant
                .linearisation((&self.q, &self.qd), self.tau)
                .map_err(|source| FmuError::Linearisation {
                    time: self.time,
                    source,
                })?;
            self.linearisation = Some(linearisation);
        }
        let system = self.linearisation.as_ref().expect("linearised above");
        for (out, &(state_row, row)) in dv_unknown.iter_mut().zip(&rows) {
            let (by_state, by_input) = if state_row {
                (&system.a, &system.b)
            } else {
                (&system.c, &system.d)
            };
            *out = columns
                .iter()
                .zip(dv_known)
                .map(|(column, &seed)| match *column {
                    Known::State(k) => by_state[(row, k)] * seed,
                    Known::Input(j) => by_input[(row, j)] * seed,
                })
                .sum();
        }
        Ok(())
    }

    /// `Q̈` and the outputs, evaluated if the cache is empty.
    fn evaluation(&mut self) -> Result<&Evaluation, FmuError> {
        if self.evaluation.is_none() {
            let mut qdd = vec![0.0; self.q.len()];
            let outputs = self
                .plant
                .evaluate((&self.q, &self.qd), self.tau, &mut qdd)
                .map_err(|source| FmuError::Dynamics {
                    time: self.time,
                    source,
                })?;
            self.evaluation = Some(Evaluation { qdd, outputs });
        }
        Ok(self.evaluation.as_ref().expect("evaluated above"))
    }

    /// `fmi2GetReal` of one variable.
    pub fn get_real(&mut self, function: &'static str, reference: u32) -> Result<f64, FmuError> {
        let quantity = self.variable(function, reference)?.quantity;
        Ok(match quantity {
            Quantity::Torque(motor) => self.tau[motor],
            Quantity::Parameter(parameter) => self.parameters.get(parameter),
            Quantity::Coordinate(i) => self.q[i],
            Quantity::Rate(i) => self.qd[i],
            Quantity::Acceleration(i) => self.evaluation()?.qdd[i],
            Quantity::TipDeflection(link) => self.evaluation()?.outputs.tip_deflections[link],
            Quantity::Position { point, axis } => self.evaluation()?.outputs.positions[point][axis],
            Quantity::TransverseAcceleration(link) => {
                self.evaluation()?.outputs.transverse_accelerations[link]
            }
            Quantity::Energy => self.evaluation()?.outputs.energy,
        })
    }

    /// `fmi2SetReal` of one variable: inputs in every state but Terminated and Error,
    /// parameters and start states before the end of initialisation; a parameter rebuilds the
    /// plant at once, so that an invalid value is refused by this call.
    pub fn set_real(
        &mut self,
        function: &'static str,
        reference: u32,
        value: f64,
    ) -> Result<(), FmuError> {
        let variable = self.variable(function, reference)?;
        let (name, quantity, causality) =
            (variable.name.clone(), variable.quantity, variable.causality);
        let before_end_of_initialisation =
            matches!(self.mode, Mode::Instantiated | Mode::Initialization);
        let not_settable = |reason| FmuError::NotSettable {
            function,
            name: name.clone(),
            reference,
            reason,
        };
        if !value.is_finite() {
            return Err(FmuError::InvalidValue {
                function,
                name,
                value,
                reason: "not a finite number".into(),
            });
        }
        match quantity {
            Quantity::Torque(motor) => {
                self.tau[motor] = value;
            }
            Quantity::Parameter(parameter) => {
                if !before_end_of_initialisation {
                    return Err(not_settable(" after initialisation (a fixed parameter)"));
                }
                if parameter == Parameter::MaxStep {
                    if value <= 0.0 {
                        return Err(FmuError::InvalidValue {
                            function,
                            name,
                            value,
                            reason: "the largest RK4 step must be positive, s".into(),
                        });
                    }
                    self.parameters.max_step = value;
                    return Ok(());
                }
                let mut parameters = self.parameters;
                parameters.set(parameter, value);
                let spec =
                    parameters
                        .apply(&self.spec)
                        .map_err(|error| FmuError::InvalidValue {
                            function,
                            name: name.clone(),
                            value,
                            reason: error.to_string(),
                        })?;
                self.plant = plant(&spec)?;
                self.parameters = parameters;
            }
            Quantity::Coordinate(i) | Quantity::Rate(i) => {
                if !before_end_of_initialisation {
                    return Err(not_settable(
                        " after initialisation (Model Exchange sets the states with fmi2SetContinuousStates)",
                    ));
                }
                if matches!(quantity, Quantity::Coordinate(_)) {
                    self.q[i] = value;
                } else {
                    self.qd[i] = value;
                }
            }
            _ => {
                debug_assert!(matches!(causality, Causality::Output | Causality::Local));
                return Err(not_settable(" (it is calculated by the model)"));
            }
        }
        self.forget();
        Ok(())
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, time: f64) -> Result<(), FmuError> {
        if !time.is_finite() {
            return Err(FmuError::Argument {
                function: "fmi2SetTime",
                message: format!("the time {time} is not finite"),
            });
        }
        self.time = time;
        Ok(())
    }

    /// `fmi2SetupExperiment`'s start time.
    pub fn set_start_time(&mut self, time: f64) -> Result<(), FmuError> {
        if !time.is_finite() {
            return Err(FmuError::Argument {
                function: "fmi2SetupExperiment",
                message: format!("the start time {time} is not finite"),
            });
        }
        self.time = time;
        Ok(())
    }

    /// `x = [Q; Q̇]` into `x`.
    pub fn continuous_states(&self, x: &mut [f64]) {
        let dof = self.q.len();
        x[..dof].copy_from_slice(&self.q);
        x[dof..].copy_from_slice(&self.qd);
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), FmuError> {
        if let Some(index) = x.iter().position(|v| !v.is_finite()) {
            return Err(FmuError::Argument {
                function: "fmi2SetContinuousStates",
                message: format!("state {} is not finite ({})", index + 1, x[index]),
            });
        }
        let dof = self.q.len();
        self.q.copy_from_slice(&x[..dof]);
        self.qd.copy_from_slice(&x[dof..]);
        self.forget();
        Ok(())
    }

    /// `ẋ = [Q̇; Q̈]` into `dx`.
    pub fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), FmuError> {
        let dof = self.q.len();
        dx[..dof].copy_from_slice(&self.qd);
        if let Some(evaluation) = &self.evaluation {
            dx[dof..].copy_from_slice(&evaluation.qdd);
            return Ok(());
        }
        self.plant
            .accelerations((&self.q, &self.qd), self.tau, &mut dx[dof..])
            .map_err(|source| FmuError::Dynamics {
                time: self.time,
                source,
            })
    }

    /// `fmi2DoStep`: from `current` over `h` by RK4 steps no longer than `max_step`, the torque
    /// held. The instance's time must be `current` (to within a millionth of the step).
    pub fn do_step(&mut self, current: f64, h: f64) -> Result<(), FmuError> {
        const FUNCTION: &str = "fmi2DoStep";
        if !(h.is_finite() && h > 0.0) {
            return Err(FmuError::Argument {
                function: FUNCTION,
                message: format!("the communication step size {h} must be positive and finite"),
            });
        }
        if !current.is_finite() || (current - self.time).abs() > 1e-6 * h {
            return Err(FmuError::Argument {
                function: FUNCTION,
                message: format!(
                    "the communication point {current} s is not the instance's time {} s",
                    self.time
                ),
            });
        }
        let ratio = h / self.parameters.max_step;
        let nearest = ratio.round();
        let steps = if (ratio - nearest).abs() <= 1e-9 * nearest {
            nearest
        } else {
            ratio.ceil()
        }
        .max(1.0);
        if steps > 1e9 {
            return Err(FmuError::Argument {
                function: FUNCTION,
                message: format!(
                    "a step of {h} s is more than 1e9 internal steps of {} s",
                    self.parameters.max_step
                ),
            });
        }
        let steps = steps as usize;
        let sub = h / steps as f64;
        self.forget();
        self.plant
            .advance((&mut self.q, &mut self.qd), self.tau, (current, sub, steps))
            .map_err(|source| FmuError::Dynamics {
                time: current,
                source,
            })?;
        if let Some(index) = self.q.iter().chain(&self.qd).position(|v| !v.is_finite()) {
            return Err(FmuError::Argument {
                function: FUNCTION,
                message: format!("state {} is not finite after the step", index + 1),
            });
        }
        self.time = current + h;
        Ok(())
    }

    /// The instance's time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether `reference` names a Real variable (the FMU has no others).
    pub fn has_real(&self, reference: u32) -> bool {
        (reference as usize) < self.variables.len()
    }
}
