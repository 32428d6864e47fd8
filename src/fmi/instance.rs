//! One FMU instance, in plain Rust (the C functions of [`super`] only translate): the FMI 2.0
//! Co-Simulation state machine, the inputs and their derivatives, the aerodynamic model (CFD
//! or ROM) stepped over each communication step, the outputs, and saved FMU states.
//!
//! Over a communication step `[t_c, t_c + h]` the inputs are held, or, where the master gave
//! their first time derivative, go linearly: `u(t_c + tau) = u + u' tau`. The derivative is
//! also the rate the kinematics need where the inputs do not carry it: `V_dot = V'` and
//! `alpha_ddot = alpha_dot'` (motion inputs), the plunge jerk `h_dddot = h_ddot'` (rigid-body
//! inputs); held inputs give those rates zero. A derivative holds for the next communication
//! step only, and setting an input clears its derivative.

use crate::aero_model::{AeroError, AeroLoads, AeroModel};
use crate::cfd_model::{CfdModel, TimeLevels};
use crate::driver::setup;
use crate::dynamics::SectionState;
use crate::dynamics::motion::SectionMotion;
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::rom::{LagState, MonitorSample, ReducedModel, RomMonitor};
use crate::sensitivity::Coefficient;
use crate::time::DualTimeSettings;

use super::resources::{Fidelity, ResourceError, Resources, Settings};
use super::variables::{BaseType, Input, Output, Role, Setting, Variable, variable};

/// Why an FMI call failed: one line for the master's logger.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct FmuError(pub String);

impl From<ResourceError> for FmuError {
    fn from(error: ResourceError) -> Self {
        Self(error.to_string())
    }
}

impl From<AeroError> for FmuError {
    fn from(error: AeroError) -> Self {
        Self(error.to_string())
    }
}

fn fail<T>(message: impl Into<String>) -> Result<T, FmuError> {
    Err(FmuError(message.into()))
}

/// Where the instance is in the FMI 2.0 Co-Simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Phase {
    /// After `fmi2Instantiate` (or `fmi2Reset`): parameters and inputs may be set.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Initialised (the steady start converged), or after a step: ready for `fmi2DoStep`.
    StepComplete,
    /// After `fmi2Terminate`: values may be read, nothing more is computed.
    Terminated,
}

impl Phase {
    fn describe(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated, not yet initialised",
            Phase::Initialization => "in initialization mode",
            Phase::StepComplete => "initialised",
            Phase::Terminated => "terminated",
        }
    }
}

/// The kinematics and loads at one instant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
struct Sample {
    kinematics: Kinematics,
    loads: AeroLoads,
}

/// The aerodynamic model an initialised instance flies with.
enum Aero {
    Cfd {
        model: Box<CfdModel>,
        pool: rayon::ThreadPool,
    },
    Rom(ReducedModel),
}

/// The model and what it last gave.
struct Running {
    aero: Aero,
    last: Sample,
    rom_error: ForceCoefficients<f64>,
    /// The CFD time step, fixed by the first communication step (BDF2 needs it constant).
    dt: Option<f64>,
}

/// A saved FMU state: the flow and its tangents (two time levels each), or the lag model's
/// states, and the few numbers around them.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    phase: Phase,
    time: f64,
    settings: Settings,
    inputs: [f64; 11],
    slopes: [f64; 11],
    running: Option<RunningSnapshot>,
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct RunningSnapshot {
    levels: Option<TimeLevels>,
    /// The lag states of a lag model (`fidelity = "rom"` with a `[lag]` table).
    lag: Option<LagState>,
    last: Sample,
    rom_error: ForceCoefficients<f64>,
    dt: Option<f64>,
}

/// One instance of the FMU.
pub struct Instance {
    resources: Resources,
    phase: Phase,
    time: f64,
    settings: Settings,
    inputs: [f64; 11],
    /// First time derivatives of the inputs for the next communication step.
    slopes: [f64; 11],
    running: Option<Running>,
}

/// The ROM-versus-CFD monitor error of one step: the live linear model about the previous
/// step (the [`RomMonitor`] of its kinematics, coefficients and derivatives) predicting the
/// coefficients at `kin`, minus the CFD's `cfd` there. Its size is the error of flying the
/// live linear model one step ahead; it vanishes with the step.
fn rom_monitor_error(
    previous: &Sample,
    kin: &Kinematics,
    cfd: &ForceCoefficients<f64>,
) -> Result<ForceCoefficients<f64>, FmuError> {
    let Some(derivatives) = previous.loads.derivatives else {
        return Ok(ForceCoefficients::default());
    };
    let monitor = RomMonitor::new(
        &previous.kinematics,
        previous.loads.coefficients,
        &derivatives,
    );
    let sample = MonitorSample {
        predicted: monitor.predict(kin)?,
        actual: *cfd,
    };
    let [cl, cd, cm] = sample.difference();
    Ok(ForceCoefficients { cl, cd, cm })
}

impl Instance {
    /// An instance of the FMU holding `resources`, with every variable at its start value.
    pub fn new(resources: Resources) -> Self {
        let settings = resources.settings();
        let inputs = resources.start_inputs();
        Self {
            resources,
            phase: Phase::Instantiated,
            time: 0.0,
            settings,
            inputs,
            slopes: [0.0; 11],
            running: None,
        }
    }

    /// Where the instance is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The time reached.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// `fmi2Reset`: back to the start values, as instantiated.
    pub fn reset(&mut self) {
        let resources = self.resources.clone();
        *self = Self::new(resources);
    }

    /// `fmi2SetupExperiment`: the start time.
    pub fn setup_experiment(&mut self, start_time: f64) -> Result<(), FmuError> {
        self.expect(&[Phase::Instantiated], "fmi2SetupExperiment")?;
        if !start_time.is_finite() {
            return fail(format!(
                "fmi2SetupExperiment: start time {start_time} is not finite"
            ));
        }
        self.time = start_time;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        self.expect(&[Phase::Instantiated], "fmi2EnterInitializationMode")?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: checks the parameters and starts the aerodynamic model at
    /// the inputs: for the CFD, the converged steady flow at the speed, angle of attack and
    /// pitch rate of the inputs (a steady pull-up; the other rates zero) and its steady
    /// tangents, as the native drivers start.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        self.expect(&[Phase::Initialization], "fmi2ExitInitializationMode")?;
        let s = self.settings;
        if s.steps_per_communication_step == 0 || s.inner_iterations == 0 {
            return fail(format!(
                "steps_per_communication_step = {} and inner_iterations = {} must be >= 1",
                s.steps_per_communication_step, s.inner_iterations
            ));
        }
        if !(s.inner_drop_orders.is_finite() && s.inner_drop_orders > 0.0) {
            return fail(format!(
                "inner_drop_orders = {} must be finite and > 0",
                s.inner_drop_orders
            ));
        }
        let kinematics = self.kinematics_at(0.0)?;
        let running = match s.fidelity {
            Fidelity::Rom => {
                let Some(model) = &self.resources.rom else {
                    return fail(
                        "fidelity = \"rom\" needs a model file, and this FMU holds none: \
                         package it with `aerosens fmu SCENARIO --model MODEL.toml`",
                    );
                };
                // The lag model where the file has one, at rest at the initial inputs.
                let mut rom = ReducedModel::from_model_file(
                    model,
                    None,
                    &kinematics,
                    super::resources::ROM_MODEL_FILE,
                )
                .map_err(|e| FmuError(e.to_string()))?;
                let loads = rom.step(&kinematics, 0.0)?;
                Running {
                    aero: Aero::Rom(rom),
                    last: Sample { kinematics, loads },
                    rom_error: ForceCoefficients::default(),
                    dt: None,
                }
            }
            Fidelity::Cfd => self.start_cfd(kinematics)?,
        };
        self.running = Some(running);
        self.phase = Phase::StepComplete;
        Ok(())
    }

    fn start_cfd(&self, kinematics: Kinematics) -> Result<Running, FmuError> {
        let scenario = &self.resources.scenario;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.settings.threads)
            .build()
            .map_err(|e| FmuError(format!("cannot start the CFD's threads: {e}")))?;
        let start = setup::steady_start(&kinematics);
        // The FMU always carries the tangents: the derivatives are outputs and the monitor
        // needs them.
        let tangents = scenario.sensitivities.solver_settings();
        let dual_time = DualTimeSettings {
            inner_iterations: self.settings.inner_iterations,
            inner_drop_orders: self.settings.inner_drop_orders,
        };
        let started = pool.install(|| {
            let grid = setup::build_grid(scenario).map_err(|e| FmuError(e.to_string()))?;
            let disc = setup::build_discretisation(scenario, &grid);
            let started =
                setup::start_cfd(scenario, disc, start, dual_time, Some(tangents), |_| {})
                    .map_err(|e| FmuError(format!("the steady start failed: {e}")))?;
            setup::require_converged_start(
                scenario,
                started.steady.steady_start_converged,
                started.steady.steady_start_drop_orders,
                "FMU's CFD",
            )
            .map_err(|e| FmuError(e.to_string()))?;
            Ok::<_, FmuError>(started)
        })?;
        let loads = AeroLoads {
            coefficients: started.coefficients,
            derivatives: started.tangents.map(|t| t.derivatives(start.v)),
        };
        Ok(Running {
            aero: Aero::Cfd {
                model: Box::new(started.model),
                pool,
            },
            last: Sample {
                kinematics: start,
                loads,
            },
            rom_error: ForceCoefficients::default(),
            dt: None,
        })
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        self.expect(&[Phase::StepComplete], "fmi2Terminate")?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    fn expect(&self, allowed: &[Phase], call: &str) -> Result<(), FmuError> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            fail(format!(
                "{call} is not allowed now: the instance is {}",
                self.phase.describe()
            ))
        }
    }

    /// The kinematics the inputs describe at `tau` into the communication step (module docs).
    fn kinematics_at(&self, tau: f64) -> Result<Kinematics, FmuError> {
        let u = |i: Input| self.inputs[i.index()] + self.slopes[i.index()] * tau;
        let rate = |i: Input| self.slopes[i.index()];
        let kin = if self.settings.rigid_body_inputs {
            SectionMotion {
                state: SectionState {
                    h: u(Input::H),
                    h_dot: u(Input::HDot),
                    theta: u(Input::Theta),
                    theta_dot: u(Input::ThetaDot),
                },
                h_ddot: u(Input::HDdot),
                h_dddot: rate(Input::HDdot),
                theta_ddot: u(Input::ThetaDdot),
            }
            .kinematics(u(Input::V))
        } else {
            Kinematics {
                v: u(Input::V),
                v_dot: rate(Input::V),
                alpha: u(Input::Alpha),
                alpha_dot: u(Input::AlphaDot),
                alpha_ddot: rate(Input::AlphaDot),
                q: u(Input::Q),
                q_dot: u(Input::QDot),
            }
        };
        if !(kin.v.is_finite() && kin.v > 0.0 && kin.v < 1.0) {
            return fail(format!(
                "the flight speed V = {} (Mach number) must lie in (0, 1)",
                kin.v
            ));
        }
        let all = [
            kin.v_dot,
            kin.alpha,
            kin.alpha_dot,
            kin.alpha_ddot,
            kin.q,
            kin.q_dot,
        ];
        if !all.iter().all(|x| x.is_finite()) {
            return fail(format!("the inputs give non-finite kinematics {kin:?}"));
        }
        Ok(kin)
    }

    /// `fmi2DoStep` from `t` (the time reached) over `h`: `steps_per_communication_step` CFD
    /// steps of `h / n` (or the ROM at the end of each). On failure the instance is put back
    /// as it was before the call, so that the master may retry or terminate.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        self.expect(&[Phase::StepComplete], "fmi2DoStep")?;
        if !(h.is_finite() && h > 0.0) {
            return fail(format!(
                "fmi2DoStep: the communication step {h} must be finite and > 0"
            ));
        }
        if !t.is_finite() || (t - self.time).abs() > 1e-9 * self.time.abs().max(1.0) {
            return fail(format!(
                "fmi2DoStep: the communication point {t} is not the time reached, {}",
                self.time
            ));
        }
        let n = self.settings.steps_per_communication_step;
        let dt = h / n as f64;
        let kinematics: Vec<Kinematics> = (1..=n)
            .map(|k| self.kinematics_at(k as f64 * dt))
            .collect::<Result<_, _>>()?;
        let running = self
            .running
            .as_mut()
            .expect("initialised instances run a model");
        if let Some(dt0) = running.dt
            && (dt - dt0).abs() > 1e-9 * dt0
        {
            return fail(format!(
                "fmi2DoStep: the CFD step would change from {dt0} to {dt} (communication step \
                 {h} over {n} steps): BDF2 needs a constant step, so keep the communication \
                 step constant"
            ));
        }
        let (last, rom_error) = (running.last, running.rom_error);
        match &mut running.aero {
            Aero::Cfd { model, pool } => {
                let levels = model.time_levels();
                let stepped = pool.install(|| {
                    let mut previous = last;
                    let mut error = rom_error;
                    for kin in &kinematics {
                        let loads = model.step(kin, dt)?;
                        let c = loads.coefficients;
                        if ![c.cl, c.cd, c.cm].iter().all(|x| x.is_finite()) {
                            return fail(format!(
                                "the CFD step to t = {} gave non-finite loads {c:?}",
                                self.time + h
                            ));
                        }
                        error = rom_monitor_error(&previous, kin, &c)?;
                        previous = Sample {
                            kinematics: *kin,
                            loads,
                        };
                    }
                    Ok((previous, error))
                });
                match stepped {
                    Ok((sample, error)) => {
                        running.last = sample;
                        running.rom_error = error;
                    }
                    Err(e) => {
                        model.restore(levels);
                        return Err(e);
                    }
                }
            }
            Aero::Rom(rom) => {
                for kin in &kinematics {
                    running.last = Sample {
                        kinematics: *kin,
                        loads: rom.step(kin, dt)?,
                    };
                }
            }
        }
        running.dt = Some(dt);
        self.time = t + h;
        self.slopes = [0.0; 11];
        Ok(())
    }

    fn variable(vr: u32, base_type: BaseType) -> Result<&'static Variable, FmuError> {
        let Some(v) = variable(vr) else {
            return fail(format!("no variable has the value reference {vr}"));
        };
        if v.base_type != base_type {
            return fail(format!(
                "value reference {vr} is `{}`, of type {}, not {}",
                v.name,
                v.base_type.element(),
                base_type.element()
            ));
        }
        Ok(v)
    }

    /// `fmi2GetReal` of one variable.
    pub fn get_real(&self, vr: u32) -> Result<f64, FmuError> {
        let v = Self::variable(vr, BaseType::Real)?;
        match v.role {
            Role::Setting(Setting::InnerDropOrders) => Ok(self.settings.inner_drop_orders),
            Role::Setting(_) => unreachable!("the only real parameter"),
            Role::Input(i) => Ok(self.inputs[i.index()]),
            Role::Output(o) => {
                let Some(running) = &self.running else {
                    return fail(format!(
                        "`{}` is computed in fmi2ExitInitializationMode (the steady start); the \
                         instance is {}",
                        v.name,
                        self.phase.describe()
                    ));
                };
                let loads = &running.last.loads;
                let pick = |c: &ForceCoefficients<f64>, which: Coefficient| match which {
                    Coefficient::Cl => c.cl,
                    Coefficient::Cd => c.cd,
                    Coefficient::Cm => c.cm,
                };
                match o {
                    Output::Coefficient(c) => Ok(pick(&loads.coefficients, c)),
                    Output::Derivative(c, g) => match &loads.derivatives {
                        Some(d) => Ok(d.get(c, g)),
                        None => fail(format!("`{}`: the model gives no derivatives", v.name)),
                    },
                    Output::RomError(c) => Ok(pick(&running.rom_error, c)),
                }
            }
        }
    }

    /// `fmi2SetReal`: every value is checked before any is set.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::variable(vr, BaseType::Real)?;
            self.check_settable(v)?;
            if !value.is_finite() {
                return fail(format!("`{}` = {value}: inputs must be finite", v.name));
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            match Self::variable(vr, BaseType::Real)?.role {
                Role::Input(i) => {
                    self.inputs[i.index()] = value;
                    self.slopes[i.index()] = 0.0;
                }
                Role::Setting(_) => self.settings.inner_drop_orders = value,
                Role::Output(_) => unreachable!("checked by check_settable"),
            }
        }
        Ok(())
    }

    fn check_settable(&self, v: &Variable) -> Result<(), FmuError> {
        match v.role {
            Role::Output(_) => fail(format!("`{}` is an output and cannot be set", v.name)),
            Role::Setting(_)
                if !matches!(self.phase, Phase::Instantiated | Phase::Initialization) =>
            {
                fail(format!(
                    "parameter `{}` is fixed once initialised: set it before \
                     fmi2ExitInitializationMode",
                    v.name
                ))
            }
            Role::Input(_) if self.phase == Phase::Terminated => {
                fail(format!("`{}`: the instance is terminated", v.name))
            }
            _ => Ok(()),
        }
    }

    /// `fmi2SetRealInputDerivatives`: first derivatives of inputs for the next communication
    /// step.
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), FmuError> {
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let v = Self::variable(vr, BaseType::Real)?;
            if !matches!(v.role, Role::Input(_)) {
                return fail(format!("`{}` is not an input", v.name));
            }
            if order != 1 {
                return fail(format!(
                    "`{}`: derivative of order {order}: the inputs are interpolated linearly, \
                     from first derivatives only",
                    v.name
                ));
            }
            if !value.is_finite() {
                return fail(format!("d`{}`/dt = {value}: must be finite", v.name));
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            if let Role::Input(i) = Self::variable(vr, BaseType::Real)?.role {
                self.slopes[i.index()] = value;
            }
        }
        Ok(())
    }

    /// `fmi2GetInteger` of one variable.
    pub fn get_integer(&self, vr: u32) -> Result<i32, FmuError> {
        let v = Self::variable(vr, BaseType::Integer)?;
        let value = match v.role {
            Role::Setting(Setting::StepsPerCommunicationStep) => {
                self.settings.steps_per_communication_step
            }
            Role::Setting(Setting::InnerIterations) => self.settings.inner_iterations,
            Role::Setting(Setting::Threads) => self.settings.threads,
            _ => unreachable!("the integer parameters"),
        };
        Ok(i32::try_from(value).unwrap_or(i32::MAX))
    }

    /// `fmi2SetInteger`: every value is checked before any is set.
    pub fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmuError> {
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::variable(vr, BaseType::Integer)?;
            self.check_settable(v)?;
            let least = if v.role == Role::Setting(Setting::Threads) {
                0
            } else {
                1
            };
            if value < least {
                return fail(format!("`{}` = {value}: must be >= {least}", v.name));
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let value = usize::try_from(value).expect("checked non-negative");
            match Self::variable(vr, BaseType::Integer)?.role {
                Role::Setting(Setting::StepsPerCommunicationStep) => {
                    self.settings.steps_per_communication_step = value
                }
                Role::Setting(Setting::InnerIterations) => self.settings.inner_iterations = value,
                Role::Setting(Setting::Threads) => self.settings.threads = value,
                _ => unreachable!("the integer parameters"),
            }
        }
        Ok(())
    }

    /// `fmi2GetBoolean` of one variable.
    pub fn get_boolean(&self, vr: u32) -> Result<bool, FmuError> {
        Self::variable(vr, BaseType::Boolean)?;
        Ok(self.settings.rigid_body_inputs)
    }

    /// `fmi2SetBoolean`.
    pub fn set_booleans(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        for &vr in vrs {
            self.check_settable(Self::variable(vr, BaseType::Boolean)?)?;
        }
        if let Some(&value) = values.last() {
            self.settings.rigid_body_inputs = value;
        }
        Ok(())
    }

    /// `fmi2GetString` of one variable.
    pub fn get_string(&self, vr: u32) -> Result<&'static str, FmuError> {
        Self::variable(vr, BaseType::String)?;
        Ok(self.settings.fidelity.name())
    }

    /// `fmi2SetString`.
    pub fn set_strings(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        let mut fidelity = self.settings.fidelity;
        for (&vr, value) in vrs.iter().zip(values) {
            let v = Self::variable(vr, BaseType::String)?;
            self.check_settable(v)?;
            let Some(f) = Fidelity::from_name(value) else {
                return fail(format!(
                    "`{}` = \"{value}\": expected \"cfd\" or \"rom\"",
                    v.name
                ));
            };
            fidelity = f;
        }
        self.settings.fidelity = fidelity;
        Ok(())
    }

    /// `fmi2GetFMUstate`: a copy of the flow and its tangents at the time reached. The flow's
    /// next step then starts as it will after a restore to this copy, so that the two repeat
    /// each other exactly.
    pub fn snapshot(&mut self) -> Snapshot {
        if let Some(Aero::Cfd { model, .. }) = self.running.as_mut().map(|r| &mut r.aero) {
            model.renew_jacobian();
        }
        Snapshot {
            phase: self.phase,
            time: self.time,
            settings: self.settings,
            inputs: self.inputs,
            slopes: self.slopes,
            running: self.running.as_ref().map(|r| RunningSnapshot {
                levels: match &r.aero {
                    Aero::Cfd { model, .. } => Some(model.time_levels()),
                    Aero::Rom(_) => None,
                },
                lag: match &r.aero {
                    Aero::Rom(ReducedModel::Lag(lag)) => Some(lag.state().clone()),
                    _ => None,
                },
                last: r.last,
                rom_error: r.rom_error,
                dt: r.dt,
            }),
        }
    }

    /// `fmi2SerializeFMUstate`: the state as bytes (postcard), tagged with the FMU's GUID.
    pub fn serialize(&self, snapshot: &Snapshot) -> Result<Vec<u8>, FmuError> {
        postcard::to_stdvec(&(self.resources.guid.as_str(), snapshot))
            .map_err(|e| FmuError(format!("cannot serialize the FMU state: {e}")))
    }

    /// `fmi2DeSerializeFMUstate`: a state serialized by an instance of this FMU.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot, FmuError> {
        let (guid, snapshot): (String, Snapshot) = postcard::from_bytes(bytes)
            .map_err(|e| FmuError(format!("not a serialized state of this FMU: {e}")))?;
        if guid != self.resources.guid {
            return fail(format!(
                "the serialized state comes from the FMU `{guid}`, not from this one, `{}`",
                self.resources.guid
            ));
        }
        Ok(snapshot)
    }

    /// `fmi2SetFMUstate`: back to a saved state of this instance's model.
    pub fn restore(&mut self, snapshot: &Snapshot) -> Result<(), FmuError> {
        match (&mut self.running, &snapshot.running) {
            (Some(running), Some(saved)) => {
                match (&mut running.aero, &saved.levels) {
                    (Aero::Cfd { model, .. }, Some(levels)) => model.restore(levels.clone()),
                    (Aero::Rom(rom), None) => match (rom, &saved.lag) {
                        (ReducedModel::Lag(lag), Some(state)) => lag.set_state(state.clone())?,
                        (ReducedModel::Taylor(_), None) => {}
                        _ => {
                            return fail(
                                "fmi2SetFMUstate: the state was saved with the other \
                                 reduced-order model",
                            );
                        }
                    },
                    _ => {
                        return fail(
                            "fmi2SetFMUstate: the state was saved with the other fidelity",
                        );
                    }
                }
                running.last = saved.last;
                running.rom_error = saved.rom_error;
                running.dt = saved.dt;
            }
            (_, None) => self.running = None,
            (None, Some(_)) => {
                return fail(
                    "fmi2SetFMUstate: the state holds a flow, but this instance has not been \
                     initialised, so it has no solver to restore it into",
                );
            }
        }
        self.phase = snapshot.phase;
        self.time = snapshot.time;
        self.settings = snapshot.settings;
        self.inputs = snapshot.inputs;
        self.slopes = snapshot.slopes;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::resources::guid;
    use crate::fmi::variables::value_reference;
    use crate::rom::{BuildOptions, ModelFile, Rom};
    use crate::scenario::Scenario;

    const SCENARIO: &str = "[case]\nname = \"rom\"\n[flow]\nmach = 0.5\nalpha_deg = 5.0\n";

    /// An instance flying the ROM of the fixture model file (made-up derivatives), initialised
    /// at `alpha = 0.1`, `alpha_dot = 0.02`, and the model itself.
    fn rom_instance() -> (Instance, Rom) {
        let summary = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/rom_steady_run/summary.json"
        );
        let options = BuildOptions {
            pivot: Some([0.25, 0.0]),
            ..BuildOptions::default()
        };
        let model = ModelFile::from_summary_json(summary, &options).unwrap();
        let rom = Rom::from_model_file(&model);
        let mut instance = Instance::new(Resources {
            scenario: Scenario::from_toml_str(SCENARIO, "test").unwrap(),
            rom: Some(model),
            guid: guid(SCENARIO, None),
        });
        instance.enter_initialization_mode().unwrap();
        set(&mut instance, Input::Alpha, 0.1);
        set(&mut instance, Input::AlphaDot, 0.02);
        instance.exit_initialization_mode().unwrap();
        (instance, rom)
    }

    fn vr(input: Input) -> u32 {
        value_reference(Role::Input(input))
    }

    fn set(instance: &mut Instance, input: Input, value: f64) {
        instance.set_reals(&[vr(input)], &[value]).unwrap();
    }

    fn cl(instance: &Instance) -> f64 {
        instance
            .get_real(value_reference(Role::Output(Output::Coefficient(
                Coefficient::Cl,
            ))))
            .unwrap()
    }

    /// Over a step with input derivatives the inputs go linearly, and the derivative of
    /// `alpha_dot` is the `alpha_ddot` of the kinematics: the loads at the end of the step are
    /// the ROM's at `u + u' h`. The derivatives hold for that step only: the next step holds
    /// the inputs as set, with `alpha_ddot = 0`.
    #[test]
    fn input_derivatives_interpolate_over_the_step() {
        let (mut instance, rom) = rom_instance();
        let (h, d_alpha, d_alpha_dot) = (2.0, 0.02, 0.003);
        instance
            .set_input_derivatives(
                &[vr(Input::Alpha), vr(Input::AlphaDot)],
                &[1, 1],
                &[d_alpha, d_alpha_dot],
            )
            .unwrap();
        instance.do_step(0.0, h).unwrap();
        let expected = |alpha, alpha_dot, alpha_ddot| Kinematics {
            alpha_dot,
            alpha_ddot,
            ..Kinematics::steady(0.5, alpha)
        };
        let interpolated = rom
            .coefficients(&expected(
                0.1 + d_alpha * h,
                0.02 + d_alpha_dot * h,
                d_alpha_dot,
            ))
            .unwrap();
        assert_eq!(cl(&instance), interpolated.cl);
        instance.do_step(h, h).unwrap();
        let held = rom.coefficients(&expected(0.1, 0.02, 0.0)).unwrap();
        assert_eq!(cl(&instance), held.cl);
        assert_ne!(held.cl, interpolated.cl);
        assert_eq!(instance.time(), 2.0 * h);
    }

    /// Derivatives of order 2, of outputs or not finite are refused and change nothing; so is
    /// a change of the communication step (BDF2 steps are constant) or a communication point
    /// other than the time reached.
    #[test]
    fn bad_derivatives_and_steps_are_refused() {
        let (mut instance, _) = rom_instance();
        let cl_vr = value_reference(Role::Output(Output::Coefficient(Coefficient::Cl)));
        for (vr, order, value, words) in [
            (vr(Input::Alpha), 2, 0.1, "order 2"),
            (cl_vr, 1, 0.1, "not an input"),
            (vr(Input::Q), 1, f64::INFINITY, "must be finite"),
        ] {
            let error = instance
                .set_input_derivatives(&[vr], &[order], &[value])
                .unwrap_err();
            assert!(error.0.contains(words), "{error}");
        }
        assert_eq!(instance.slopes, [0.0; 11]);
        instance.do_step(0.0, 1.0).unwrap();
        let error = instance.do_step(1.0, 1.5).unwrap_err();
        assert!(error.0.contains("BDF2 needs a constant step"), "{error}");
        let error = instance.do_step(3.0, 1.0).unwrap_err();
        assert!(error.0.contains("not the time reached, 1"), "{error}");
        instance.do_step(1.0, 1.0).unwrap();
    }

    /// An instance flying the lag model carries its states in the FMU state: a state saved,
    /// serialized and restored after further steps gives the same loads on the same steps
    /// again, and those loads depend on the states (the lag has memory of the motion).
    #[test]
    fn lag_states_are_carried_in_the_fmu_state() {
        let dir = tempfile::tempdir().unwrap();
        crate::rom::build::tests::write_fixture(dir.path());
        let options = BuildOptions {
            pivot: Some([0.25, 0.0]),
            alpha_range_deg: Some([4.0, 6.0]),
            ..BuildOptions::default()
        };
        let model =
            ModelFile::from_run_dir(dir.path(), &options, &crate::rom::FitSettings::default())
                .unwrap();
        let mut instance = Instance::new(Resources {
            scenario: Scenario::from_toml_str(SCENARIO, "test").unwrap(),
            rom: Some(model),
            guid: guid(SCENARIO, None),
        });
        instance.enter_initialization_mode().unwrap();
        set(&mut instance, Input::Alpha, 5f64.to_radians());
        instance.exit_initialization_mode().unwrap();
        let step = |instance: &mut Instance, alpha_dot: f64| {
            set(instance, Input::AlphaDot, alpha_dot);
            instance.do_step(instance.time(), 1.0).unwrap();
            cl(instance)
        };
        for _ in 0..5 {
            step(&mut instance, 0.01);
        }
        let snapshot = instance.snapshot();
        let bytes = instance.serialize(&snapshot).unwrap();
        let ahead: Vec<f64> = (0..3).map(|_| step(&mut instance, 0.0)).collect();
        let restored = instance.deserialize(&bytes).unwrap();
        instance.restore(&restored).unwrap();
        let again: Vec<f64> = (0..3).map(|_| step(&mut instance, 0.0)).collect();
        assert_eq!(ahead, again);
        // With the rate held at 0 the lag states relax: the loads change from step to step.
        assert!((ahead[2] - ahead[0]).abs() > 1e-6, "{ahead:?}");
    }
}
