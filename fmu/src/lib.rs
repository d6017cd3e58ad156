//! The FMI 2.0 shared library of the arm (Model Exchange and Co-Simulation): every function of
//! `fmi2Functions.h`, exported by hand with the C ABI. The arm is not compiled in: each
//! instance reads the spec from the FMU's `resources/spec.toml` (written by `flexarm fmu`),
//! checks the description's GUID against it and builds the generated closed form that fits
//! ([`plant`]), so one library serves every spec. [`instance`] holds the state machine and the
//! numbers; this file only turns the C arguments into Rust values and back.
//!
//! Every call checks its pointers, value references and array lengths and the instance's
//! state; a failure is logged through the host's logger (category `logStatusError`) and
//! returns `fmi2Error`. A panic is caught at the boundary and reported the same way, so the
//! host never sees one. Instances share nothing.
//!
//! Directional derivatives are the exact linearisation of `flexarm linearise` (the generated
//! Jacobians). Not provided (the model description says so): getting and setting the FMU state, input derivatives and output derivatives of Co-Simulation,
//! asynchronous steps.

#![allow(
    clippy::missing_safety_doc,
    reason = "the C functions of the FMI 2.0 standard, whose pointers the host provides as the standard states"
)]

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

pub mod ffi;
pub mod instance;
pub mod plant;

use ffi::{
    Boolean, CallbackFunctions, Component, EventInfo, FmiString, FmuType, HostLogger, Integer,
    Real, Status, StatusKind, ValueReference, CO_SIMULATION, FALSE, LAST_SUCCESSFUL_TIME,
    MODEL_EXCHANGE, TERMINATED, TRUE,
};
use instance::{FmuError, Instance, Interface, Mode};
use model_spec::Spec;
use validate::fmi::{guid, SPEC_RESOURCE};

/// What the host's `fmi2Component` points to: the instance and the host's logger.
struct Hosted {
    logger: HostLogger,
    instance: Instance,
}

impl Hosted {
    fn log(&self, status: Status, category: &str, message: &str) {
        self.logger
            .log(&self.instance.name, status, category, message);
    }
}

/// Runs `body` on the instance behind `component`: `fmi2OK`, or `fmi2Error` with the error
/// logged (a panic too, which also puts the instance in the state Error).
unsafe fn call(
    component: Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance) -> Result<(), FmuError>,
) -> Status {
    if component.is_null() {
        return Status::Error;
    }
    // SAFETY: a non-null component is one that fmi2Instantiate returned and fmi2FreeInstance
    // has not freed (the standard's contract with the host).
    let hosted = unsafe { &mut *component.cast::<Hosted>() };
    let result = catch_unwind(AssertUnwindSafe(|| body(&mut hosted.instance)));
    match result {
        Ok(Ok(())) => {
            if hosted.instance.logging_on {
                hosted.log(Status::Ok, "logAll", function);
            }
            Status::Ok
        }
        Ok(Err(error)) => {
            if matches!(error, FmuError::Dynamics { .. }) {
                hosted.instance.mode = Mode::Error;
            }
            hosted.log(Status::Error, "logStatusError", &error.to_string());
            Status::Error
        }
        Err(_) => {
            hosted.instance.mode = Mode::Error;
            hosted.log(
                Status::Error,
                "logStatusError",
                &format!("{function}: internal error"),
            );
            Status::Error
        }
    }
}

/// The `n` values at `pointer` (none for `n = 0`, whatever the pointer).
unsafe fn slice<'a, T>(
    pointer: *const T,
    n: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a [T], FmuError> {
    if n == 0 {
        Ok(&[])
    } else if pointer.is_null() {
        Err(FmuError::NullPointer { function, argument })
    } else {
        // SAFETY: the host passes `n` values at a non-null pointer (fmi2Functions.h).
        Ok(unsafe { std::slice::from_raw_parts(pointer, n) })
    }
}

/// [`slice`] for an array the library writes.
unsafe fn slice_mut<'a, T>(
    pointer: *mut T,
    n: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a mut [T], FmuError> {
    if n == 0 {
        Ok(&mut [])
    } else if pointer.is_null() {
        Err(FmuError::NullPointer { function, argument })
    } else {
        // SAFETY: as in `slice`, for an array the host provides for the results.
        Ok(unsafe { std::slice::from_raw_parts_mut(pointer, n) })
    }
}

/// A pointer the library writes one value to.
unsafe fn out<'a, T>(
    pointer: *mut T,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a mut T, FmuError> {
    // SAFETY: a non-null pointer to one value (fmi2Functions.h).
    unsafe { pointer.as_mut() }.ok_or(FmuError::NullPointer { function, argument })
}

/// The states in which values may be read.
const READABLE: [Mode; 6] = [
    Mode::Initialization,
    Mode::Event,
    Mode::ContinuousTime,
    Mode::StepComplete,
    Mode::Terminated,
    Mode::Error,
];

/// The states in which values may be written (which values, [`Instance::set_real`] decides).
const WRITABLE: [Mode; 5] = [
    Mode::Instantiated,
    Mode::Initialization,
    Mode::Event,
    Mode::ContinuousTime,
    Mode::StepComplete,
];

// ---- Inquiry and logging ----

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> FmiString {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> FmiString {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: Boolean,
    n_categories: usize,
    categories: *const FmiString,
) -> Status {
    unsafe {
        call(c, "fmi2SetDebugLogging", |instance| {
            slice(
                categories,
                n_categories,
                "fmi2SetDebugLogging",
                "categories",
            )?;
            instance.logging_on = logging_on != FALSE;
            Ok(())
        })
    }
}

// ---- Creation and destruction ----

/// A C string argument as UTF-8.
unsafe fn text(
    pointer: FmiString,
    function: &'static str,
    argument: &'static str,
) -> Result<String, FmuError> {
    if pointer.is_null() {
        return Err(FmuError::NullPointer { function, argument });
    }
    // SAFETY: a NUL-terminated string from the host.
    let c_str = unsafe { CStr::from_ptr(pointer) };
    c_str
        .to_str()
        .map(str::to_owned)
        .map_err(|_| FmuError::Argument {
            function,
            message: format!("{argument} is not UTF-8"),
        })
}

/// The folder that `fmuResourceLocation` (a `file:` URI) names.
fn resource_folder(uri: &str) -> Result<PathBuf, String> {
    let path = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .ok_or_else(|| format!("fmuResourceLocation {uri:?} is not a file: URI"))?;
    let decoded = percent_encoding::percent_decode_str(path)
        .decode_utf8()
        .map_err(|_| format!("fmuResourceLocation {uri:?} does not decode to UTF-8"))?;
    Ok(PathBuf::from(decoded.as_ref()))
}

/// The instance of the archive's spec, after the GUID check.
fn instantiate(
    name: String,
    fmu_type: FmuType,
    guid_given: &str,
    resources: &str,
    logging_on: bool,
) -> Result<Instance, FmuError> {
    const FUNCTION: &str = "fmi2Instantiate";
    let argument = |message: String| FmuError::Argument {
        function: FUNCTION,
        message,
    };
    let interface = match fmu_type {
        MODEL_EXCHANGE => Interface::ModelExchange,
        CO_SIMULATION => Interface::CoSimulation,
        other => {
            return Err(argument(format!(
                "fmuType {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
            )))
        }
    };
    let path = resource_folder(resources)
        .map_err(argument)?
        .join(SPEC_RESOURCE);
    let spec_toml = std::fs::read_to_string(&path)
        .map_err(|error| argument(format!("cannot read {}: {error}", path.display())))?;
    let expected = guid(&spec_toml);
    if guid_given != expected {
        return Err(argument(format!(
            "the GUID {guid_given} is not the one of {} ({expected}): the model description belongs to another FMU",
            path.display()
        )));
    }
    let spec = Spec::from_toml_str(&spec_toml)
        .map_err(|error| argument(format!("{}: {error}", path.display())))?;
    Instance::new(name, interface, spec, logging_on)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: FmiString,
    fmu_type: FmuType,
    fmu_guid: FmiString,
    fmu_resource_location: FmiString,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    // SAFETY: null, or the host's callbacks.
    let Some(callbacks) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    let logger = HostLogger::new(callbacks);
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or NUL-terminated strings from the host.
        let name = unsafe { text(instance_name, "fmi2Instantiate", "instanceName") }?;
        let guid_given = unsafe { text(fmu_guid, "fmi2Instantiate", "fmuGUID") }?;
        let resources = unsafe {
            text(
                fmu_resource_location,
                "fmi2Instantiate",
                "fmuResourceLocation",
            )
        }?;
        instantiate(name, fmu_type, &guid_given, &resources, logging_on != FALSE)
    }));
    let name = if instance_name.is_null() {
        String::new()
    } else {
        // SAFETY: a NUL-terminated string from the host.
        unsafe { CStr::from_ptr(instance_name) }
            .to_string_lossy()
            .into_owned()
    };
    match result {
        Ok(Ok(instance)) => Box::into_raw(Box::new(Hosted { logger, instance })).cast(),
        Ok(Err(error)) => {
            logger.log(&name, Status::Error, "logStatusError", &error.to_string());
            std::ptr::null_mut()
        }
        Err(_) => {
            logger.log(
                &name,
                Status::Error,
                "logStatusError",
                "fmi2Instantiate: internal error",
            );
            std::ptr::null_mut()
        }
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if !c.is_null() {
        // SAFETY: a component of fmi2Instantiate, freed once (the host's contract).
        drop(unsafe { Box::from_raw(c.cast::<Hosted>()) });
    }
}

// ---- Initialisation, termination, reset ----

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: Boolean,
    _tolerance: Real,
    start_time: Real,
    stop_time_defined: Boolean,
    stop_time: Real,
) -> Status {
    unsafe {
        call(c, "fmi2SetupExperiment", |instance| {
            instance.require("fmi2SetupExperiment", &[Mode::Instantiated])?;
            if stop_time_defined != FALSE && (stop_time.is_nan() || stop_time < start_time) {
                return Err(FmuError::Argument {
                    function: "fmi2SetupExperiment",
                    message: format!(
                        "the stop time {stop_time} is before the start time {start_time}"
                    ),
                });
            }
            instance.set_start_time(start_time)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    unsafe {
        call(c, "fmi2EnterInitializationMode", |instance| {
            instance.require("fmi2EnterInitializationMode", &[Mode::Instantiated])?;
            instance.mode = Mode::Initialization;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    unsafe {
        call(c, "fmi2ExitInitializationMode", |instance| {
            instance.require("fmi2ExitInitializationMode", &[Mode::Initialization])?;
            instance.mode = match instance.interface {
                Interface::ModelExchange => Mode::Event,
                Interface::CoSimulation => Mode::StepComplete,
            };
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    unsafe {
        call(c, "fmi2Terminate", |instance| {
            instance.require(
                "fmi2Terminate",
                &[Mode::Event, Mode::ContinuousTime, Mode::StepComplete],
            )?;
            instance.mode = Mode::Terminated;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    unsafe { call(c, "fmi2Reset", Instance::reset) }
}

// ---- Getting and setting values ----

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Real,
) -> Status {
    const F: &str = "fmi2GetReal";
    unsafe {
        call(c, F, |instance| {
            let references = slice(vr, nvr, F, "vr")?;
            let values = slice_mut(value, nvr, F, "value")?;
            instance.require(F, &READABLE)?;
            for (reference, value) in references.iter().zip(values) {
                *value = instance.get_real(F, *reference)?;
            }
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Real,
) -> Status {
    const F: &str = "fmi2SetReal";
    unsafe {
        call(c, F, |instance| {
            let references = slice(vr, nvr, F, "vr")?;
            let values = slice(value, nvr, F, "value")?;
            instance.require(F, &WRITABLE)?;
            for (reference, value) in references.iter().zip(values) {
                instance.set_real(F, *reference, *value)?;
            }
            Ok(())
        })
    }
}

/// Get or set of a type the FMU has no variable of: fine for no references, else an error
/// naming the first.
unsafe fn no_variables_of(
    c: Component,
    function: &'static str,
    kind: &'static str,
    vr: *const ValueReference,
    nvr: usize,
    modes: &'static [Mode],
) -> Status {
    unsafe {
        call(c, function, |instance| {
            let references = slice(vr, nvr, function, "vr")?;
            instance.require(function, modes)?;
            match references.first() {
                None => Ok(()),
                Some(&reference) => Err(FmuError::UnknownReference {
                    function,
                    kind,
                    reference,
                }),
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Integer,
) -> Status {
    let _ = value;
    unsafe { no_variables_of(c, "fmi2GetInteger", "Integer", vr, nvr, &READABLE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Boolean,
) -> Status {
    let _ = value;
    unsafe { no_variables_of(c, "fmi2GetBoolean", "Boolean", vr, nvr, &READABLE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut FmiString,
) -> Status {
    let _ = value;
    unsafe { no_variables_of(c, "fmi2GetString", "String", vr, nvr, &READABLE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Integer,
) -> Status {
    let _ = value;
    unsafe { no_variables_of(c, "fmi2SetInteger", "Integer", vr, nvr, &WRITABLE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Boolean,
) -> Status {
    let _ = value;
    unsafe { no_variables_of(c, "fmi2SetBoolean", "Boolean", vr, nvr, &WRITABLE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const FmiString,
) -> Status {
    let _ = value;
    unsafe { no_variables_of(c, "fmi2SetString", "String", vr, nvr, &WRITABLE) }
}

// ---- Capabilities this FMU does not declare ----

/// A function whose capability the model description does not declare.
unsafe fn unsupported(c: Component, function: &'static str, reason: &'static str) -> Status {
    unsafe {
        call(c, function, |_| {
            Err(FmuError::Unsupported { function, reason })
        })
    }
}

const NO_FMU_STATE: &str = "canGetAndSetFMUstate and canSerializeFMUstate are false";

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: Component,
    _state: *mut *mut std::ffi::c_void,
) -> Status {
    unsafe { unsupported(c, "fmi2GetFMUstate", NO_FMU_STATE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, _state: *mut std::ffi::c_void) -> Status {
    unsafe { unsupported(c, "fmi2SetFMUstate", NO_FMU_STATE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Component,
    _state: *mut *mut std::ffi::c_void,
) -> Status {
    unsafe { unsupported(c, "fmi2FreeFMUstate", NO_FMU_STATE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Component,
    _state: *mut std::ffi::c_void,
    _size: *mut usize,
) -> Status {
    unsafe { unsupported(c, "fmi2SerializedFMUstateSize", NO_FMU_STATE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    _state: *mut std::ffi::c_void,
    _bytes: *mut c_char,
    _size: usize,
) -> Status {
    unsafe { unsupported(c, "fmi2SerializeFMUstate", NO_FMU_STATE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    _bytes: *const c_char,
    _size: usize,
    _state: *mut *mut std::ffi::c_void,
) -> Status {
    unsafe { unsupported(c, "fmi2DeSerializeFMUstate", NO_FMU_STATE) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    unknown: *const ValueReference,
    n_unknown: usize,
    known: *const ValueReference,
    n_known: usize,
    dv_known: *const Real,
    dv_unknown: *mut Real,
) -> Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    unsafe {
        call(c, F, |instance| {
            let unknowns = slice(unknown, n_unknown, F, "vUnknown_ref")?;
            let knowns = slice(known, n_known, F, "vKnown_ref")?;
            let seeds = slice(dv_known, n_known, F, "dvKnown")?;
            let results = slice_mut(dv_unknown, n_unknown, F, "dvUnknown")?;
            instance.require(
                F,
                &[
                    Mode::Initialization,
                    Mode::Event,
                    Mode::ContinuousTime,
                    Mode::StepComplete,
                    Mode::Terminated,
                ],
            )?;
            instance.directional_derivative((unknowns, knowns), seeds, results)
        })
    }
}

// ---- Model Exchange ----

const ME: Interface = Interface::ModelExchange;

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Component) -> Status {
    const F: &str = "fmi2EnterEventMode";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            instance.require(F, &[Mode::Event, Mode::ContinuousTime])?;
            instance.mode = Mode::Event;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Component, event_info: *mut EventInfo) -> Status {
    const F: &str = "fmi2NewDiscreteStates";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            let info = out(event_info, F, "fmi2eventInfo")?;
            instance.require(F, &[Mode::Event])?;
            *info = EventInfo {
                new_discrete_states_needed: FALSE,
                terminate_simulation: FALSE,
                nominals_of_continuous_states_changed: FALSE,
                values_of_continuous_states_changed: FALSE,
                next_event_time_defined: FALSE,
                next_event_time: 0.0,
            };
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Component) -> Status {
    const F: &str = "fmi2EnterContinuousTimeMode";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            instance.require(F, &[Mode::Event])?;
            instance.mode = Mode::ContinuousTime;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Component,
    _no_set_fmu_state_prior: Boolean,
    enter_event_mode: *mut Boolean,
    terminate_simulation: *mut Boolean,
) -> Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            let enter = out(enter_event_mode, F, "enterEventMode")?;
            let terminate = out(terminate_simulation, F, "terminateSimulation")?;
            instance.require(F, &[Mode::ContinuousTime])?;
            (*enter, *terminate) = (FALSE, FALSE);
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: Component, time: Real) -> Status {
    const F: &str = "fmi2SetTime";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            instance.require(F, &[Mode::Event, Mode::ContinuousTime])?;
            instance.set_time(time)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: Component,
    x: *const Real,
    nx: usize,
) -> Status {
    const F: &str = "fmi2SetContinuousStates";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            check_count(F, "continuous states", instance.state_count(), nx)?;
            let states = slice(x, nx, F, "x")?;
            instance.require(F, &[Mode::Event, Mode::ContinuousTime])?;
            instance.set_continuous_states(states)
        })
    }
}

/// An error unless `found` is `expected`.
fn check_count(
    function: &'static str,
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), FmuError> {
    if found == expected {
        Ok(())
    } else {
        Err(FmuError::WrongCount {
            function,
            what,
            expected,
            found,
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: Component,
    derivatives: *mut Real,
    nx: usize,
) -> Status {
    const F: &str = "fmi2GetDerivatives";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            check_count(F, "state derivatives", instance.state_count(), nx)?;
            let dx = slice_mut(derivatives, nx, F, "derivatives")?;
            instance.require(
                F,
                &[
                    Mode::Initialization,
                    Mode::Event,
                    Mode::ContinuousTime,
                    Mode::Terminated,
                    Mode::Error,
                ],
            )?;
            instance.derivatives(dx)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: Component,
    indicators: *mut Real,
    ni: usize,
) -> Status {
    const F: &str = "fmi2GetEventIndicators";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            check_count(F, "event indicators", 0, ni)?;
            slice_mut(indicators, ni, F, "eventIndicators")?;
            instance.require(
                F,
                &[
                    Mode::Initialization,
                    Mode::Event,
                    Mode::ContinuousTime,
                    Mode::Terminated,
                    Mode::Error,
                ],
            )
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: Component, x: *mut Real, nx: usize) -> Status {
    const F: &str = "fmi2GetContinuousStates";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            check_count(F, "continuous states", instance.state_count(), nx)?;
            let states = slice_mut(x, nx, F, "x")?;
            instance.require(
                F,
                &[
                    Mode::Initialization,
                    Mode::Event,
                    Mode::ContinuousTime,
                    Mode::Terminated,
                    Mode::Error,
                ],
            )?;
            instance.continuous_states(states);
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: Component,
    x_nominal: *mut Real,
    nx: usize,
) -> Status {
    const F: &str = "fmi2GetNominalsOfContinuousStates";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, ME)?;
            check_count(F, "continuous states", instance.state_count(), nx)?;
            let nominals = slice_mut(x_nominal, nx, F, "x_nominal")?;
            instance.require(
                F,
                &[
                    Mode::Instantiated,
                    Mode::Initialization,
                    Mode::Event,
                    Mode::ContinuousTime,
                    Mode::Terminated,
                    Mode::Error,
                ],
            )?;
            nominals.fill(1.0);
            Ok(())
        })
    }
}

// ---- Co-Simulation ----

const CS: Interface = Interface::CoSimulation;

const NO_INPUT_DERIVATIVES: &str =
    "canInterpolateInputs is false and maxOutputDerivativeOrder is 0";

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const Integer,
    _value: *const Real,
) -> Status {
    unsafe { unsupported(c, "fmi2SetRealInputDerivatives", NO_INPUT_DERIVATIVES) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const Integer,
    _value: *mut Real,
) -> Status {
    unsafe { unsupported(c, "fmi2GetRealOutputDerivatives", NO_INPUT_DERIVATIVES) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Component,
    current_communication_point: Real,
    communication_step_size: Real,
    _no_set_fmu_state_prior: Boolean,
) -> Status {
    const F: &str = "fmi2DoStep";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, CS)?;
            instance.require(F, &[Mode::StepComplete])?;
            instance.do_step(current_communication_point, communication_step_size)
        })
    }
}

const SYNCHRONOUS: &str = "fmi2DoStep always completes synchronously";

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
    unsafe { unsupported(c, "fmi2CancelStep", SYNCHRONOUS) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Component,
    _kind: StatusKind,
    _value: *mut Status,
) -> Status {
    unsafe { unsupported(c, "fmi2GetStatus", SYNCHRONOUS) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Component,
    kind: StatusKind,
    value: *mut Real,
) -> Status {
    const F: &str = "fmi2GetRealStatus";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, CS)?;
            let value = out(value, F, "value")?;
            if kind != LAST_SUCCESSFUL_TIME {
                return Err(FmuError::Argument { function: F, message: format!("status kind {kind} has no Real value (fmi2LastSuccessfulTime is {LAST_SUCCESSFUL_TIME})") });
            }
            *value = instance.time();
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Component,
    _kind: StatusKind,
    _value: *mut Integer,
) -> Status {
    unsafe {
        unsupported(
            c,
            "fmi2GetIntegerStatus",
            "no status kind has an Integer value",
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Component,
    kind: StatusKind,
    value: *mut Boolean,
) -> Status {
    const F: &str = "fmi2GetBooleanStatus";
    unsafe {
        call(c, F, |instance| {
            instance.require_interface(F, CS)?;
            let value = out(value, F, "value")?;
            if kind != TERMINATED {
                return Err(FmuError::Argument {
                    function: F,
                    message: format!(
                        "status kind {kind} has no Boolean value (fmi2Terminated is {TERMINATED})"
                    ),
                });
            }
            *value = if instance.mode == Mode::Terminated {
                TRUE
            } else {
                FALSE
            };
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Component,
    _kind: StatusKind,
    _value: *mut FmiString,
) -> Status {
    unsafe { unsupported(c, "fmi2GetStringStatus", SYNCHRONOUS) }
}
