//! The C types of FMI 2.0 (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`) as the exported
//! functions see them, and the host's logger.

use std::ffi::{c_char, c_int, c_uint, c_void, CString};

/// `fmi2Component`: the instance, as the host holds it.
pub type Component = *mut c_void;
/// `fmi2ComponentEnvironment`.
pub type ComponentEnvironment = *mut c_void;
/// `fmi2ValueReference`.
pub type ValueReference = c_uint;
/// `fmi2Real`.
pub type Real = f64;
/// `fmi2Integer`.
pub type Integer = c_int;
/// `fmi2Boolean`.
pub type Boolean = c_int;
/// `fmi2String`.
pub type FmiString = *const c_char;
/// `fmi2True`.
pub const TRUE: Boolean = 1;
/// `fmi2False`.
pub const FALSE: Boolean = 0;

/// `fmi2Status`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(
    dead_code,
    reason = "the host reads every status; the library returns some"
)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// `fmi2Type`.
pub type FmuType = c_int;
/// `fmi2ModelExchange`.
pub const MODEL_EXCHANGE: FmuType = 0;
/// `fmi2CoSimulation`.
pub const CO_SIMULATION: FmuType = 1;

/// `fmi2StatusKind`.
pub type StatusKind = c_int;
/// `fmi2LastSuccessfulTime`.
pub const LAST_SUCCESSFUL_TIME: StatusKind = 2;
/// `fmi2Terminated`.
pub const TERMINATED: StatusKind = 3;

/// `fmi2CallbackLogger`: C-variadic, called with the format `"%s"` and the message, so that a
/// `%` in a message is never read as a conversion.
pub type Logger =
    unsafe extern "C" fn(ComponentEnvironment, FmiString, Status, FmiString, FmiString, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(ComponentEnvironment, Status)>,
    pub component_environment: ComponentEnvironment,
}

/// `fmi2EventInfo`.
#[repr(C)]
pub struct EventInfo {
    pub new_discrete_states_needed: Boolean,
    pub terminate_simulation: Boolean,
    pub nominals_of_continuous_states_changed: Boolean,
    pub values_of_continuous_states_changed: Boolean,
    pub next_event_time_defined: Boolean,
    pub next_event_time: Real,
}

/// The host's logger with its environment, copied from the callbacks at instantiation (the
/// standard lets the host free its struct afterwards).
#[derive(Clone, Copy)]
pub struct HostLogger {
    logger: Option<Logger>,
    environment: ComponentEnvironment,
}

// The environment is the host's opaque pointer, handed back unchanged on the host's calls.
unsafe impl Send for HostLogger {}

impl HostLogger {
    /// The logger of `callbacks`.
    pub fn new(callbacks: &CallbackFunctions) -> HostLogger {
        HostLogger {
            logger: callbacks.logger,
            environment: callbacks.component_environment,
        }
    }

    /// Sends `message` for the instance `name` with `status` and `category` to the host.
    pub fn log(&self, name: &str, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else {
            return;
        };
        let text = |s: &str| CString::new(s.replace('\0', " ")).unwrap_or_default();
        let (name, category, message) = (text(name), text(category), text(message));
        let format = c"%s";
        // SAFETY: the host's logger, with NUL-terminated strings that outlive the call and the
        // format "%s" matching the one string argument.
        unsafe {
            logger(
                self.environment,
                name.as_ptr(),
                status,
                category.as_ptr(),
                format.as_ptr(),
                message.as_ptr(),
            );
        }
    }
}
