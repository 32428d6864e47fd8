//! The aerodynamic model as an FMI 2.0 Co-Simulation FMU (issue 8).
//!
//! This package's `cdylib` exports the 34 functions of FMI 2.0 for Co-Simulation (common and
//! co-simulation ones) with C linkage; `aerosens fmu` zips it with `modelDescription.xml` and
//! `resources/` ([`package`]). Each function only translates between C and the plain-Rust
//! [`Instance`]: pointers to slices, `fmi2Status` from `Result`, every error
//! reported to the master's logger as one line and returned as `fmi2Error`. A panic never
//! crosses the boundary: it is caught, logged, and leaves the instance refusing everything
//! but `fmi2FreeInstance`.
//!
//! What FMI 2.0 offers and this FMU does not (each returns `fmi2Error` with a message):
//! directional derivatives, output derivatives, asynchronous steps (`fmi2CancelStep`, the
//! status queries other than the last successful time).
//!
//! Module map: [`variables`] (the one table of variables), [`resources`] (what the FMU
//! carries, the start values), [`description`] (`modelDescription.xml`), [`instance`] (the
//! state machine and the stepping), [`package`] (writing the `.fmu`).

// The FMI 2.0 names are the C standard's, and every unsafe function's contract is the
// standard's: valid pointers to arrays of the given lengths, a component from fmi2Instantiate.
#![allow(non_snake_case, clippy::missing_safety_doc)]

pub mod description;
pub mod instance;
pub mod package;
pub mod resources;
pub mod variables;

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use instance::{FmuError, Instance, Snapshot};
use resources::Resources;

/// The model identifier: the name of the shared library in `binaries/linux64/`.
pub const MODEL_IDENTIFIER: &str = "aerosens";

const OK: c_int = 0;
const ERROR: c_int = 3;
const CO_SIMULATION: c_int = 1;
const LAST_SUCCESSFUL_TIME: c_int = 2;
const TERMINATED: c_int = 3;

/// `fmi2CallbackLogger`, variadic; the message goes as the format itself (with `%` doubled),
/// since masters written in Python (FMPy) print the format without formatting it.
type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<LoggerFn>,
    // The memory functions are not used (canNotUseMemoryManagementFunctions), nor is
    // stepFinished (no asynchronous steps); they are here for the layout.
    _allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    _free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    _step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

/// The master's logger, as given to `fmi2Instantiate`.
struct Logger {
    callback: Option<LoggerFn>,
    environment: *mut c_void,
    instance_name: CString,
    logging_on: bool,
}

impl Logger {
    /// Sends `message` to the master; errors always, the rest only with logging on.
    fn log(&self, status: c_int, category: &CStr, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        if status != ERROR && !self.logging_on {
            return;
        }
        let format =
            CString::new(message.replace('\0', " ").replace('%', "%%")).unwrap_or_default();
        // SAFETY: the master's callback, with NUL-terminated strings that outlive the call and
        // a format without conversions.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                format.as_ptr(),
            );
        }
    }
}

/// What `fmi2Component` points to.
struct Component {
    instance: Instance,
    logger: Logger,
    /// Why a panic left the instance unusable.
    broken: Option<String>,
}

/// The message of a caught panic.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_owned())
}

/// Runs `body` on the component `c` with the panic caught, logging any error under the name of
/// the FMI `function`.
unsafe fn call(
    c: *mut c_void,
    function: &str,
    body: impl FnOnce(&mut Component) -> Result<(), FmuError>,
) -> c_int {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null component is the pointer fmi2Instantiate returned (the caller's
    // contract), not yet freed.
    let component = unsafe { &mut *c.cast::<Component>() };
    if let Some(reason) = &component.broken {
        let message = format!(
            "{function}: the instance is unusable after an internal error ({reason}); free it"
        );
        component.logger.log(ERROR, c"logStatusError", &message);
        return ERROR;
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| body(component)));
    match outcome {
        Ok(Ok(())) => OK,
        Ok(Err(error)) => {
            let message = format!("{function}: {error}");
            component.logger.log(ERROR, c"logStatusError", &message);
            ERROR
        }
        Err(payload) => {
            let reason = panic_message(payload.as_ref());
            let message = format!("{function}: internal error: {reason}");
            component.logger.log(ERROR, c"logStatusError", &message);
            component.broken = Some(reason);
            ERROR
        }
    }
}

/// A slice from a C array, empty for `n = 0`.
unsafe fn slice<'a, T>(pointer: *const T, n: usize, what: &str) -> Result<&'a [T], FmuError> {
    if n == 0 {
        return Ok(&[]);
    }
    if pointer.is_null() {
        return Err(FmuError(format!("{what}: null array of length {n}")));
    }
    // SAFETY: the caller's contract, an array of `n` elements.
    Ok(unsafe { std::slice::from_raw_parts(pointer, n) })
}

/// A mutable slice from a C array, empty for `n = 0`.
unsafe fn slice_mut<'a, T>(pointer: *mut T, n: usize, what: &str) -> Result<&'a mut [T], FmuError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if pointer.is_null() {
        return Err(FmuError(format!("{what}: null array of length {n}")));
    }
    // SAFETY: the caller's contract, an array of `n` elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(pointer, n) })
}

/// The body of the `fmi2Get*` functions: the value of each reference in `vr` into `value`,
/// read by `get`; all or nothing.
unsafe fn get_values<T: Copy>(
    c: *mut c_void,
    function: &str,
    vr: *const u32,
    nvr: usize,
    value: *mut T,
    get: impl Fn(&Instance, u32) -> Result<T, FmuError>,
) -> c_int {
    unsafe {
        call(c, function, |component| {
            let values: Vec<T> = slice(vr, nvr, "vr")?
                .iter()
                .map(|&r| get(&component.instance, r))
                .collect::<Result<_, _>>()?;
            slice_mut(value, nvr, "value")?.copy_from_slice(&values);
            Ok(())
        })
    }
}

/// A string from C, or `None` for a null pointer.
unsafe fn text(pointer: *const c_char) -> Option<String> {
    // SAFETY: a non-null pointer is a NUL-terminated string (the caller's contract).
    (!pointer.is_null()).then(|| {
        unsafe { CStr::from_ptr(pointer) }
            .to_string_lossy()
            .into_owned()
    })
}

/// The folder of a `fmuResourceLocation` URI: `file:///path`, `file://localhost/path` or
/// `file:/path`, percent-encoded.
pub fn resource_folder(uri: &str) -> Result<PathBuf, String> {
    let Some(rest) = uri.strip_prefix("file:") else {
        return Err(format!(
            "fmuResourceLocation `{uri}` is not a file URI: the FMU must be unpacked to a local \
             folder"
        ));
    };
    let path = match rest.strip_prefix("//") {
        Some(authority_and_path) => {
            let slash = authority_and_path
                .find('/')
                .unwrap_or(authority_and_path.len());
            let (authority, path) = authority_and_path.split_at(slash);
            if !(authority.is_empty() || authority == "localhost") {
                return Err(format!(
                    "fmuResourceLocation `{uri}` names the host `{authority}`: only local \
                     folders can be read"
                ));
            }
            path
        }
        None => rest,
    };
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = path
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("fmuResourceLocation `{uri}`: bad percent-encoding"))?;
            decoded.push(hex);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    let path = String::from_utf8(decoded)
        .map_err(|_| format!("fmuResourceLocation `{uri}` is not UTF-8 once decoded"))?;
    Ok(PathBuf::from(path))
}

/// `fmi2GetTypesPlatform`: the platform of the type definitions: `"default"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: the FMI version implemented: `"2.0"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: turns the logging of debug messages on or off.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    logging_on: c_int,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> c_int {
    unsafe {
        call(c, "fmi2SetDebugLogging", |component| {
            component.logger.logging_on = logging_on != 0;
            Ok(())
        })
    }
}

/// `fmi2Instantiate`: creates an instance from the FMU's resources; null if they are unusable (the
/// reason logged).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    let outcome = catch_unwind(|| {
        // SAFETY: the master's arguments, per the standard.
        let (name, guid, location) =
            unsafe { (text(instance_name), text(guid), text(resource_location)) };
        let (callback, environment) = if functions.is_null() {
            (None, std::ptr::null_mut())
        } else {
            // SAFETY: a non-null pointer to the master's callback struct.
            let f = unsafe { &*functions };
            (f.logger, f.component_environment)
        };
        let logger = Logger {
            callback,
            environment,
            instance_name: CString::new(name.unwrap_or_default().replace('\0', " "))
                .unwrap_or_default(),
            logging_on: logging_on != 0,
        };
        let made = (|| {
            if fmu_type != CO_SIMULATION {
                return Err(format!(
                    "fmuType = {fmu_type}: this FMU is for Co-Simulation (fmi2CoSimulation = 1) \
                     only"
                ));
            }
            let folder = resource_folder(&location.unwrap_or_default())?;
            let resources = Resources::load(&folder).map_err(|e| format!("{e:#}"))?;
            let guid = guid.unwrap_or_default();
            if guid != resources.guid {
                return Err(format!(
                    "fmuGUID `{guid}` is not this FMU's `{}`: the model description and the \
                     resources come from different packagings",
                    resources.guid
                ));
            }
            Ok(Instance::new(resources))
        })();
        match made {
            Ok(instance) => Box::into_raw(Box::new(Component {
                instance,
                logger,
                broken: None,
            }))
            .cast::<c_void>(),
            Err(message) => {
                logger.log(
                    ERROR,
                    c"logStatusError",
                    &format!("fmi2Instantiate: {message}"),
                );
                std::ptr::null_mut()
            }
        }
    });
    outcome.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: frees an instance made by `fmi2Instantiate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: the pointer fmi2Instantiate returned, freed once (the caller's contract).
        let component = unsafe { Box::from_raw(c.cast::<Component>()) };
        let _ = catch_unwind(AssertUnwindSafe(|| drop(component)));
    }
}

/// `fmi2SetupExperiment`: sets the start time of the simulation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: c_int,
    _stop_time: f64,
) -> c_int {
    unsafe {
        call(c, "fmi2SetupExperiment", |component| {
            component.instance.setup_experiment(start_time)
        })
    }
}

/// `fmi2EnterInitializationMode`: enters initialization mode: inputs and settings may be set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int {
    unsafe {
        call(c, "fmi2EnterInitializationMode", |component| {
            component.instance.enter_initialization_mode()
        })
    }
}

/// `fmi2ExitInitializationMode`: leaves initialization mode: converges the steady start (CFD) or
/// evaluates the model (ROM).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int {
    unsafe {
        call(c, "fmi2ExitInitializationMode", |component| {
            component.instance.exit_initialization_mode()?;
            component.logger.log(
                OK,
                c"logAll",
                "initialised: the aerodynamic model started at the inputs",
            );
            Ok(())
        })
    }
}

/// `fmi2Terminate`: ends the simulation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> c_int {
    unsafe {
        call(c, "fmi2Terminate", |component| {
            component.instance.terminate()
        })
    }
}

/// `fmi2Reset`: returns the instance to its state just after `fmi2Instantiate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> c_int {
    unsafe {
        call(c, "fmi2Reset", |component| {
            component.instance.reset();
            Ok(())
        })
    }
}

/// `fmi2GetReal`: reads real variables by value reference.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *mut f64,
) -> c_int {
    unsafe { get_values(c, "fmi2GetReal", vr, nvr, value, |i, r| i.get_real(r)) }
}

/// `fmi2GetInteger`: reads integer variables by value reference.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *mut c_int,
) -> c_int {
    unsafe { get_values(c, "fmi2GetInteger", vr, nvr, value, |i, r| i.get_integer(r)) }
}

/// `fmi2GetBoolean`: reads boolean variables by value reference.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *mut c_int,
) -> c_int {
    unsafe {
        get_values(c, "fmi2GetBoolean", vr, nvr, value, |i, r| {
            i.get_boolean(r).map(c_int::from)
        })
    }
}

/// The C string of a fidelity name, static so that the pointer outlives the call.
fn static_c_string(name: &str) -> *const c_char {
    match name {
        "rom" => c"rom".as_ptr(),
        _ => c"cfd".as_ptr(),
    }
}

/// `fmi2GetString`: reads string variables by value reference.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *mut *const c_char,
) -> c_int {
    unsafe {
        get_values(c, "fmi2GetString", vr, nvr, value, |i, r| {
            i.get_string(r).map(static_c_string)
        })
    }
}

/// `fmi2SetReal`: sets real inputs or settings by value reference.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *const f64,
) -> c_int {
    unsafe {
        call(c, "fmi2SetReal", |component| {
            let (vrs, values) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            component.instance.set_reals(vrs, values)
        })
    }
}

/// `fmi2SetInteger`: sets integer settings by value reference.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *const c_int,
) -> c_int {
    unsafe {
        call(c, "fmi2SetInteger", |component| {
            let (vrs, values) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            component.instance.set_integers(vrs, values)
        })
    }
}

/// `fmi2SetBoolean`: sets boolean settings by value reference.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *const c_int,
) -> c_int {
    unsafe {
        call(c, "fmi2SetBoolean", |component| {
            let (vrs, values) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            let values: Vec<bool> = values.iter().map(|&b| b != 0).collect();
            component.instance.set_booleans(vrs, &values)
        })
    }
}

/// `fmi2SetString`: sets string settings by value reference (the fidelity, `"cfd"` or `"rom"`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    value: *const *const c_char,
) -> c_int {
    unsafe {
        call(c, "fmi2SetString", |component| {
            let (vrs, pointers) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            let values: Vec<String> = pointers
                .iter()
                .map(|&p| text(p).ok_or_else(|| FmuError("value: a null string".to_owned())))
                .collect::<Result<_, _>>()?;
            let values: Vec<&str> = values.iter().map(String::as_str).collect();
            component.instance.set_strings(vrs, &values)
        })
    }
}

/// `fmi2GetFMUstate`: copies the instance's state (the flow and its tangents at the time
/// reached) into a new snapshot.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    unsafe {
        call(c, "fmi2GetFMUstate", |component| {
            if state.is_null() {
                return Err(FmuError("FMUstate: a null pointer".to_owned()));
            }
            let snapshot = component.instance.snapshot();
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snapshot)).cast::<c_void>();
            } else {
                // A state given back is overwritten in place.
                *(*state).cast::<Snapshot>() = snapshot;
            }
            Ok(())
        })
    }
}

/// `fmi2SetFMUstate`: restores the instance to a snapshot from `fmi2GetFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, state: *mut c_void) -> c_int {
    unsafe {
        call(c, "fmi2SetFMUstate", |component| {
            if state.is_null() {
                return Err(FmuError("FMUstate: a null state".to_owned()));
            }
            component.instance.restore(&*state.cast::<Snapshot>())
        })
    }
}

/// `fmi2FreeFMUstate`: frees a snapshot from `fmi2GetFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    unsafe {
        call(c, "fmi2FreeFMUstate", |_| {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw((*state).cast::<Snapshot>()));
                *state = std::ptr::null_mut();
            }
            Ok(())
        })
    }
}

fn unsupported(what: &str) -> Result<(), FmuError> {
    Err(FmuError(format!("not supported by this FMU: {what}")))
}

/// `fmi2SerializedFMUstateSize`: the size in bytes of a snapshot once serialized.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
) -> c_int {
    unsafe {
        call(c, "fmi2SerializedFMUstateSize", |component| {
            if state.is_null() || size.is_null() {
                return Err(FmuError("FMUstate or size: a null pointer".to_owned()));
            }
            let bytes = component.instance.serialize(&*state.cast::<Snapshot>())?;
            *size = bytes.len();
            Ok(())
        })
    }
}

/// `fmi2SerializeFMUstate`: writes a snapshot into the master's buffer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: *mut c_void,
    state: *mut c_void,
    serialized: *mut c_char,
    size: usize,
) -> c_int {
    unsafe {
        call(c, "fmi2SerializeFMUstate", |component| {
            if state.is_null() {
                return Err(FmuError("FMUstate: a null state".to_owned()));
            }
            let bytes = component.instance.serialize(&*state.cast::<Snapshot>())?;
            if bytes.len() != size {
                return Err(FmuError(format!(
                    "the buffer holds {size} bytes, the state {} (fmi2SerializedFMUstateSize)",
                    bytes.len()
                )));
            }
            slice_mut(serialized.cast::<u8>(), size, "serializedState")?.copy_from_slice(&bytes);
            Ok(())
        })
    }
}

/// `fmi2DeSerializeFMUstate`: reads a snapshot back from serialized bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    serialized: *const c_char,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    unsafe {
        call(c, "fmi2DeSerializeFMUstate", |component| {
            if state.is_null() {
                return Err(FmuError("FMUstate: a null pointer".to_owned()));
            }
            let bytes = slice(serialized.cast::<u8>(), size, "serializedState")?;
            let snapshot = component.instance.deserialize(bytes)?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snapshot)).cast::<c_void>();
            } else {
                *(*state).cast::<Snapshot>() = snapshot;
            }
            Ok(())
        })
    }
}

/// `fmi2GetDirectionalDerivative`: not provided: returns `fmi2Error` with a message.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _unknown: *const u32,
    _n_unknown: usize,
    _known: *const u32,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> c_int {
    unsafe {
        call(c, "fmi2GetDirectionalDerivative", |_| {
            unsupported(
                "directional derivatives (providesDirectionalDerivative = false); the stability \
                 derivatives are outputs",
            )
        })
    }
}

/// `fmi2SetRealInputDerivatives`: sets the time derivatives of real inputs over the next
/// communication step.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    vr: *const u32,
    nvr: usize,
    order: *const c_int,
    value: *const f64,
) -> c_int {
    unsafe {
        call(c, "fmi2SetRealInputDerivatives", |component| {
            let vrs = slice(vr, nvr, "vr")?;
            let (orders, values) = (slice(order, nvr, "order")?, slice(value, nvr, "value")?);
            component
                .instance
                .set_input_derivatives(vrs, orders, values)
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not provided: returns `fmi2Error` with a message.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const u32,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> c_int {
    unsafe {
        call(c, "fmi2GetRealOutputDerivatives", |_| {
            unsupported("output derivatives (maxOutputDerivativeOrder = 0)")
        })
    }
}

/// `fmi2DoStep`: advances the simulation by one communication step.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: c_int,
) -> c_int {
    unsafe {
        call(c, "fmi2DoStep", |component| {
            component
                .instance
                .do_step(current_communication_point, communication_step_size)
        })
    }
}

/// `fmi2CancelStep`: not provided (steps are synchronous): returns `fmi2Error` with a message.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_int {
    unsafe {
        call(c, "fmi2CancelStep", |_| {
            unsupported("fmi2CancelStep: fmi2DoStep always completes before it returns")
        })
    }
}

/// `fmi2GetStatus`: status queries of asynchronous steps: not provided, returns `fmi2Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, _value: *mut c_int) -> c_int {
    unsafe {
        call(c, "fmi2GetStatus", |_| {
            unsupported("fmi2GetStatus: fmi2DoStep is never pending")
        })
    }
}

/// `fmi2GetRealStatus`: the time of the last successful step (`fmi2LastSuccessfulTime`); other
/// kinds are refused.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, value: *mut f64) -> c_int {
    unsafe {
        call(c, "fmi2GetRealStatus", |component| {
            if kind != LAST_SUCCESSFUL_TIME || value.is_null() {
                return unsupported("fmi2GetRealStatus other than fmi2LastSuccessfulTime");
            }
            *value = component.instance.time();
            Ok(())
        })
    }
}

/// `fmi2GetIntegerStatus`: status queries of asynchronous steps: not provided, returns `fmi2Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: *mut c_void,
    _kind: c_int,
    _value: *mut c_int,
) -> c_int {
    unsafe {
        call(c, "fmi2GetIntegerStatus", |_| {
            unsupported("fmi2GetIntegerStatus: there is no integer status")
        })
    }
}

/// `fmi2GetBooleanStatus`: status queries of asynchronous steps: not provided, returns `fmi2Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: *mut c_void,
    kind: c_int,
    value: *mut c_int,
) -> c_int {
    unsafe {
        call(c, "fmi2GetBooleanStatus", |_| {
            if kind != TERMINATED || value.is_null() {
                return unsupported("fmi2GetBooleanStatus other than fmi2Terminated");
            }
            // The FMU never asks to end the simulation.
            *value = 0;
            Ok(())
        })
    }
}

/// `fmi2GetStringStatus`: status queries of asynchronous steps: not provided, returns `fmi2Error`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: *mut c_void,
    _kind: c_int,
    _value: *mut *const c_char,
) -> c_int {
    unsafe {
        call(c, "fmi2GetStringStatus", |_| {
            unsupported("fmi2GetStringStatus: fmi2DoStep is never pending")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The forms of file URI masters pass, with percent-encoding; other schemes and hosts are
    /// refused with a message.
    #[test]
    fn resource_location_uris_give_local_folders() {
        for uri in [
            "file:///fmus/my%20fmu/resources",
            "file://localhost/fmus/my%20fmu/resources",
            "file:/fmus/my%20fmu/resources",
        ] {
            assert_eq!(
                resource_folder(uri).unwrap(),
                PathBuf::from("/fmus/my fmu/resources"),
                "{uri}"
            );
        }
        assert!(
            resource_folder("http://host/x")
                .unwrap_err()
                .contains("not a file URI")
        );
        assert!(
            resource_folder("file://host/x")
                .unwrap_err()
                .contains("`host`")
        );
        assert!(
            resource_folder("file:///x%2")
                .unwrap_err()
                .contains("percent")
        );
    }
}
