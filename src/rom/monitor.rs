//! The live check of the reduced-order model against the CFD (issue 7): before each flow step
//! a [`Rom`] about the last step's state, with the last step's live derivatives, predicts the
//! loads at the kinematics the step will be taken with,
//!
//! ```text
//! C_pred^(n+1) = C^n + sum_g C_g^n (g^(n+1) - g^n),
//! ```
//!
//! then the CFD computes them, and the difference is recorded. The error is that of the linear
//! model over one step: zero for loads that are a linear function of the five parameters, and
//! growing with whatever the parameters do not hold (second-order terms in the motion, the
//! wake's memory of the earlier motion).
//!
//! [`RomMonitor`] holds the model and running statistics (no history, so it can live inside an
//! FMU); [`Monitored`] wraps any [`AeroModel`] that returns derivatives and runs the monitor
//! around each of its steps.
//!
//! [`Observed`] is the other check: a lag model ([`LagRom`]) with its own states runs beside
//! the CFD from the start, stepped with the same kinematics (the motion flown), never reset to
//! the CFD's loads. Its difference from the CFD is the honest simulation error of flying the
//! lag model along that motion, and its states are warm for a swap.

use serde::Serialize;

use super::{LagRom, ReferenceState, Rom};
use crate::aero_model::{AeroError, AeroLoads, AeroModel};
use crate::kinematics::Kinematics;
use crate::loads::ForceCoefficients;
use crate::sensitivity::{StabilityDerivatives, non_dimensional_parameters};

/// One monitored step: what the model predicted and what the CFD gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorSample {
    /// The reduced-order model's prediction.
    pub predicted: ForceCoefficients<f64>,
    /// The CFD's coefficients.
    pub actual: ForceCoefficients<f64>,
}

impl MonitorSample {
    /// `predicted - actual` for Cl, Cd, Cm.
    pub fn difference(&self) -> [f64; 3] {
        let (p, a) = (&self.predicted, &self.actual);
        [p.cl - a.cl, p.cd - a.cd, p.cm - a.cm]
    }
}

/// Running statistics of one coefficient.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Running {
    sum_squares: f64,
    max_abs: f64,
    min_actual: f64,
    max_actual: f64,
}

impl Default for Running {
    fn default() -> Self {
        Self {
            sum_squares: 0.0,
            max_abs: 0.0,
            min_actual: f64::INFINITY,
            max_actual: f64::NEG_INFINITY,
        }
    }
}

/// The monitor's error for one coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MonitorError {
    /// Root mean square of `predicted - actual` over the monitored steps.
    pub rms: f64,
    /// Largest `|predicted - actual|`.
    pub max: f64,
    /// Peak-to-peak of the CFD values over the monitored steps (and the start).
    pub peak_to_peak: f64,
    /// `rms` in percent of `peak_to_peak` (`None` when the CFD value did not change).
    pub rms_pct: Option<f64>,
    /// `max` in percent of `peak_to_peak`.
    pub max_pct: Option<f64>,
}

/// The monitor's error for Cl, Cd and Cm, as `summary.json` reports it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MonitorSummary {
    /// Monitored steps.
    pub steps: usize,
    /// Lift coefficient.
    pub cl: MonitorError,
    /// Drag coefficient.
    pub cd: MonitorError,
    /// Moment coefficient about the pivot.
    pub cm: MonitorError,
}

/// Running statistics of predictions against the CFD, for Cl, Cd and Cm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Statistics {
    steps: usize,
    running: [Running; 3],
}

impl Statistics {
    /// Starting from the CFD's loads `start` (in the peak-to-peak).
    pub(crate) fn new(start: &ForceCoefficients<f64>) -> Self {
        let mut running = [Running::default(); 3];
        for (r, c) in running.iter_mut().zip(components(start)) {
            r.min_actual = c;
            r.max_actual = c;
        }
        Self { steps: 0, running }
    }

    pub(crate) fn record(&mut self, sample: &MonitorSample) {
        for ((r, d), c) in self
            .running
            .iter_mut()
            .zip(sample.difference())
            .zip(components(&sample.actual))
        {
            r.sum_squares += d * d;
            r.max_abs = r.max_abs.max(d.abs());
            r.min_actual = r.min_actual.min(c);
            r.max_actual = r.max_actual.max(c);
        }
        self.steps += 1;
    }

    pub(crate) fn summary(&self) -> MonitorSummary {
        let error = |r: &Running| {
            let rms = if self.steps == 0 {
                0.0
            } else {
                (r.sum_squares / self.steps as f64).sqrt()
            };
            let peak_to_peak = r.max_actual - r.min_actual;
            let pct = |x: f64| (peak_to_peak > 0.0).then(|| 100.0 * x / peak_to_peak);
            MonitorError {
                rms,
                max: r.max_abs,
                peak_to_peak,
                rms_pct: pct(rms),
                max_pct: pct(r.max_abs),
            }
        };
        MonitorSummary {
            steps: self.steps,
            cl: error(&self.running[0]),
            cd: error(&self.running[1]),
            cm: error(&self.running[2]),
        }
    }
}

/// A reduced-order model updated from live derivatives, and the statistics of its one-step
/// predictions against the loads that followed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RomMonitor {
    rom: Rom,
    statistics: Statistics,
}

impl RomMonitor {
    /// Starts from the loads `coefficients` and derivatives `derivatives` at the kinematics
    /// `kin` (normally the converged steady start and its steady tangents).
    pub fn new(
        kin: &Kinematics,
        coefficients: ForceCoefficients<f64>,
        derivatives: &StabilityDerivatives,
    ) -> Self {
        Self {
            rom: Rom::new(reference_at(kin, coefficients), *derivatives),
            statistics: Statistics::new(&coefficients),
        }
    }

    /// The model about the last recorded state with its derivatives.
    pub fn rom(&self) -> &Rom {
        &self.rom
    }

    /// The model's loads at `kin` (before the CFD computes them).
    pub fn predict(&self, kin: &Kinematics) -> Result<ForceCoefficients<f64>, AeroError> {
        self.rom.coefficients(kin)
    }

    /// Records the CFD's loads `actual` at `kin` against the prediction made for them, and
    /// moves the model to that state with the derivatives `derivatives` computed there.
    pub fn record(
        &mut self,
        kin: &Kinematics,
        predicted: ForceCoefficients<f64>,
        actual: ForceCoefficients<f64>,
        derivatives: &StabilityDerivatives,
    ) -> MonitorSample {
        let sample = MonitorSample { predicted, actual };
        self.statistics.record(&sample);
        self.rom.update(reference_at(kin, actual), derivatives);
        sample
    }

    /// RMS and largest difference so far, absolute and in percent of the CFD's peak-to-peak.
    pub fn summary(&self) -> MonitorSummary {
        self.statistics.summary()
    }
}

fn components(c: &ForceCoefficients<f64>) -> [f64; 3] {
    [c.cl, c.cd, c.cm]
}

/// The state of the kinematics `kin` with the loads `coefficients` there.
fn reference_at(kin: &Kinematics, coefficients: ForceCoefficients<f64>) -> ReferenceState {
    ReferenceState {
        parameters: non_dimensional_parameters(kin),
        coefficients,
    }
}

/// An aerodynamic model whose every step is predicted by a [`RomMonitor`] first.
pub struct Monitored<A: AeroModel> {
    inner: A,
    monitor: RomMonitor,
    /// The monitor before the last step, to take it again.
    before_last_step: Option<RomMonitor>,
    last: Option<MonitorSample>,
}

impl<A: AeroModel> Monitored<A> {
    /// Monitors `inner`, whose live derivatives must come with every step's loads, starting
    /// from `monitor`.
    pub fn new(inner: A, monitor: RomMonitor) -> Self {
        Self {
            inner,
            monitor,
            before_last_step: None,
            last: None,
        }
    }

    /// The monitored model.
    pub fn inner(&self) -> &A {
        &self.inner
    }

    /// The monitor.
    pub fn monitor(&self) -> &RomMonitor {
        &self.monitor
    }

    /// Prediction and result of the last step.
    pub fn last_sample(&self) -> Option<&MonitorSample> {
        self.last.as_ref()
    }
}

impl<A: AeroModel> AeroModel for Monitored<A> {
    /// Predicts the loads at `kin`, advances the inner model, records the difference and
    /// updates the model with the new derivatives. The inner model's loads are returned.
    fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<AeroLoads, AeroError> {
        let predicted = self.monitor.predict(kin)?;
        let loads = self.inner.step(kin, dt)?;
        let Some(derivatives) = &loads.derivatives else {
            return Err(AeroError::NoDerivatives);
        };
        self.before_last_step = Some(self.monitor);
        self.last = Some(
            self.monitor
                .record(kin, predicted, loads.coefficients, derivatives),
        );
        Ok(loads)
    }

    fn undo_step(&mut self) -> Result<(), AeroError> {
        let Some(monitor) = self.before_last_step.take() else {
            return Err(AeroError::NoStepToUndo("the monitored model"));
        };
        self.inner.undo_step()?;
        self.monitor = monitor;
        self.last = None;
        Ok(())
    }
}

/// An aerodynamic model (the CFD) with a lag model beside it, stepped with the same
/// kinematics and its own states (module docs).
pub struct Observed<A: AeroModel> {
    inner: A,
    observer: LagRom,
    statistics: Statistics,
    /// Statistics before the last step, to take it again.
    before_last_step: Option<Statistics>,
    last: Option<MonitorSample>,
}

impl<A: AeroModel> Observed<A> {
    /// Observes `inner`, whose loads at the start are `start`, with `observer` (at rest at the
    /// start, normally).
    pub fn new(inner: A, observer: LagRom, start: &ForceCoefficients<f64>) -> Self {
        Self {
            inner,
            observer,
            statistics: Statistics::new(start),
            before_last_step: None,
            last: None,
        }
    }

    /// The observed model.
    pub fn inner(&self) -> &A {
        &self.inner
    }

    /// The lag model with its states now.
    pub fn observer(&self) -> &LagRom {
        &self.observer
    }

    /// Prediction and result of the last step.
    pub fn last_sample(&self) -> Option<&MonitorSample> {
        self.last.as_ref()
    }

    /// RMS and largest difference of the observer from the observed model so far.
    pub fn summary(&self) -> MonitorSummary {
        self.statistics.summary()
    }
}

impl<A: AeroModel> AeroModel for Observed<A> {
    /// Steps the observer and the inner model with the same kinematics and records the
    /// difference; the inner model's loads are returned.
    fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<AeroLoads, AeroError> {
        let predicted = self.observer.step(kin, dt)?.coefficients;
        let loads = match self.inner.step(kin, dt) {
            Ok(loads) => loads,
            Err(error) => {
                self.observer.undo_step()?;
                return Err(error);
            }
        };
        self.before_last_step = Some(self.statistics);
        let sample = MonitorSample {
            predicted,
            actual: loads.coefficients,
        };
        self.statistics.record(&sample);
        self.last = Some(sample);
        Ok(loads)
    }

    fn undo_step(&mut self) -> Result<(), AeroError> {
        let Some(statistics) = self.before_last_step.take() else {
            return Err(AeroError::NoStepToUndo("the monitored model"));
        };
        self.inner.undo_step()?;
        self.observer.undo_step()?;
        self.statistics = statistics;
        self.last = None;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensitivity::Parameter;

    /// Loads that are exactly linear in the five parameters, with the derivatives of that
    /// linear law: what the reduced-order model assumes.
    struct LinearAero {
        rom: Rom,
        /// A load the parameters do not hold (memory), added to Cm: `extra * t`.
        extra: f64,
        t: f64,
    }

    impl AeroModel for LinearAero {
        fn step(&mut self, kin: &Kinematics, dt: f64) -> Result<AeroLoads, AeroError> {
            self.t += dt;
            let mut loads = self.rom.step(kin, dt)?;
            loads.coefficients.cm += self.extra * self.t;
            Ok(loads)
        }

        fn undo_step(&mut self) -> Result<(), AeroError> {
            Ok(())
        }
    }

    fn derivatives() -> StabilityDerivatives {
        StabilityDerivatives {
            cl: [7.5, -3.0, 20.0, 7.0, -4.0],
            cd: [0.02, 0.1, -1.0, 0.0, 0.2],
            cm: [0.03, -1.3, 7.0, -0.9, -1.0],
        }
    }

    fn kinematics(t: f64) -> Kinematics {
        let (a, w) = (0.02, 0.07);
        Kinematics {
            v: 0.5,
            v_dot: 0.0,
            alpha: 0.087 + a * (w * t).sin(),
            alpha_dot: a * w * (w * t).cos(),
            alpha_ddot: -a * w * w * (w * t).sin(),
            q: a * w * (w * t).cos(),
            q_dot: -a * w * w * (w * t).sin(),
        }
    }

    fn run(extra: f64) -> MonitorSummary {
        let reference = ReferenceState {
            parameters: [0.087, 0.0, 0.0, 0.0, 0.0],
            coefficients: ForceCoefficients {
                cl: 0.6,
                cd: 0.001,
                cm: 0.004,
            },
        };
        let aero = LinearAero {
            rom: Rom::new(reference, derivatives()),
            extra,
            t: 0.0,
        };
        let start = kinematics(0.0);
        let c0 = aero.rom.coefficients(&start).unwrap();
        let mut monitored = Monitored::new(aero, RomMonitor::new(&start, c0, &derivatives()));
        let dt = 1.0;
        for n in 1..=200 {
            monitored.step(&kinematics(n as f64 * dt), dt).unwrap();
        }
        monitored.monitor().summary()
    }

    /// Loads linear in the parameters are predicted to round-off at every step; a drift the
    /// parameters do not hold shows as its own one-step change, `extra dt`, in Cm alone.
    #[test]
    fn monitor_error_is_what_the_parameters_do_not_hold() {
        let exact = run(0.0);
        assert_eq!(exact.steps, 200);
        for e in [exact.cl, exact.cd, exact.cm] {
            assert!(e.max < 1e-14, "{exact:?}");
        }
        assert!(exact.cl.peak_to_peak > 0.1, "{exact:?}");
        let drifting = run(1e-5);
        assert!(drifting.cl.max < 1e-14, "{drifting:?}");
        assert!((drifting.cm.max - 1e-5).abs() < 1e-15, "{drifting:?}");
        assert!((drifting.cm.rms - 1e-5).abs() < 1e-15, "{drifting:?}");
        let pct = drifting.cm.max_pct.unwrap();
        assert!((pct - 100.0 * 1e-5 / drifting.cm.peak_to_peak).abs() < 1e-9);
    }

    /// A repeated step leaves the monitor as if it had been taken once: the statistics and
    /// the model are those before the first attempt.
    #[test]
    fn undo_restores_the_monitor() {
        let reference = ReferenceState {
            parameters: [0.0; 5],
            coefficients: ForceCoefficients::default(),
        };
        let mut d = StabilityDerivatives::default();
        d.cl[Parameter::Alpha.index()] = 6.0;
        let aero = LinearAero {
            rom: Rom::new(reference, d),
            extra: 0.0,
            t: 0.0,
        };
        let start = kinematics(0.0);
        let mut m = Monitored::new(
            aero,
            RomMonitor::new(&start, ForceCoefficients::default(), &d),
        );
        let before = *m.monitor();
        m.step(&kinematics(1.0), 1.0).unwrap();
        assert_ne!(*m.monitor(), before);
        m.undo_step().unwrap();
        assert_eq!(*m.monitor(), before);
        assert!(m.last_sample().is_none());
        assert!(m.undo_step().is_err(), "one level only");
    }

    /// A model that returns no derivatives cannot be monitored: a clear error, not a panic.
    #[test]
    fn a_model_without_derivatives_is_an_error() {
        struct NoDerivatives;
        impl AeroModel for NoDerivatives {
            fn step(&mut self, _: &Kinematics, _: f64) -> Result<AeroLoads, AeroError> {
                Ok(AeroLoads {
                    coefficients: ForceCoefficients::default(),
                    derivatives: None,
                })
            }
        }
        let start = kinematics(0.0);
        let monitor = RomMonitor::new(
            &start,
            ForceCoefficients::default(),
            &StabilityDerivatives::default(),
        );
        let error = Monitored::new(NoDerivatives, monitor)
            .step(&kinematics(1.0), 1.0)
            .unwrap_err();
        assert!(error.to_string().contains("sensitivities"), "{error}");
    }

    /// A lag model observing a copy of itself has no error, however the motion goes; the
    /// observer's states follow the motion (they are warm), and an undone step leaves both
    /// as before.
    #[test]
    fn observer_of_its_own_model_has_no_error() {
        let model = crate::rom::lag::tests::model();
        let start = kinematics(0.0);
        let twin = LagRom::at_rest(model.clone(), &start);
        let c0 = twin.coefficients();
        let mut observed = Observed::new(twin.clone(), twin, &c0);
        for n in 1..=100 {
            observed.step(&kinematics(n as f64), 1.0).unwrap();
        }
        let summary = observed.summary();
        assert_eq!(summary.steps, 100);
        assert_eq!(summary.cl.max, 0.0, "{summary:?}");
        assert!(summary.cl.peak_to_peak > 0.05, "{summary:?}");
        assert_ne!(
            observed.observer().state(),
            LagRom::at_rest(model, &start).state()
        );
        let before = observed.observer().state().clone();
        observed.step(&kinematics(101.0), 1.0).unwrap();
        observed.undo_step().unwrap();
        assert_eq!(observed.observer().state(), &before);
        assert_eq!(observed.summary(), summary);
    }
}
