//! Rigid-body dynamics with the aerodynamics off and with a quasi-steady aerodynamic model
//! (docs/design.md section 8, rung 8, issue 6): both plant backends against the analytic
//! spring-mass-damper
//! (response, frequency, damping, observed order under step refinement), the two
//! eigenfrequencies of the typical section against its analytic 2-DOF eigenvalues, angular
//! stops, and the time accuracy of the plant-aerodynamics coupling.

use std::f64::consts::PI;
use std::path::Path;

use aerosens::aero_model::{AeroError, AeroLoads, AeroModel};
use aerosens::dynamics::identification::fit_damped_modes;
use aerosens::dynamics::{
    Backend, Coupling, CouplingSettings, RigidBodyModel, Section, SectionLoads, SectionState,
};
use aerosens::kinematics::Kinematics;
use aerosens::loads::ForceCoefficients;

/// Mach number of the reference case.
const V: f64 = 0.5;

/// The free-to-pitch rig of `models/`, with a structural damping ratio `zeta` and its stops
/// taken off.
fn rig(zeta: f64) -> Section {
    let model = RigidBodyModel::from_file(Path::new("models/free_pitch_rig.toml")).unwrap();
    let mut section = model.section(V);
    section.pitch_damping = 2.0 * zeta * (section.pitch_stiffness * section.inertia).sqrt();
    section.stops = None;
    section
}

/// The exact response of `I x'' + C x' + K x = f0 sin(w_f t)`, `x = theta - theta_rest`, from
/// `x(0) = x0`, `x'(0) = 0` (underdamped).
fn spring_mass_damper(section: &Section, x0: f64, f0: f64, w_f: f64) -> impl Fn(f64) -> f64 {
    let w = (section.pitch_stiffness / section.inertia).sqrt();
    let zeta = section.pitch_damping / (2.0 * (section.pitch_stiffness * section.inertia).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    // Particular solution P sin(w_f t) + Q cos(w_f t).
    let (a, b) = (w * w - w_f * w_f, 2.0 * zeta * w * w_f);
    let f = f0 / section.inertia;
    let (p, q) = (f * a / (a * a + b * b), -f * b / (a * a + b * b));
    let c1 = x0 - q;
    let c2 = (-p * w_f + zeta * w * c1) / wd;
    move |t| {
        (-zeta * w * t).exp() * (c1 * (wd * t).cos() + c2 * (wd * t).sin())
            + p * (w_f * t).sin()
            + q * (w_f * t).cos()
    }
}

/// Pitch history of a plant released from `x0` above rest under the moment `f0 sin(w_f t)`,
/// sampled at the ends of `steps` steps of `dt`, the moment handed to the plant as the
/// coupling does: its values at the two ends of each step.
fn release(
    backend: Backend,
    section: &Section,
    x0: f64,
    (f0, w_f): (f64, f64),
    dt: f64,
    steps: usize,
) -> Vec<(f64, f64)> {
    let start = SectionState {
        theta: section.rest_angle + x0,
        ..SectionState::default()
    };
    let mut plant = backend.plant(*section, start);
    let moment = |t: f64| SectionLoads {
        force: 0.0,
        moment: f0 * (w_f * t).sin(),
    };
    let mut history = vec![(0.0, x0)];
    for n in 0..steps {
        let t = n as f64 * dt;
        plant.step(&moment(t), &moment(t + dt), dt).unwrap();
        history.push((t + dt, plant.state().theta - section.rest_angle));
    }
    history
}

/// Largest error of a history against the exact response, relative to `scale`.
fn max_error(history: &[(f64, f64)], exact: &dyn Fn(f64) -> f64, scale: f64) -> f64 {
    history
        .iter()
        .map(|&(t, x)| (x - exact(t)).abs() / scale)
        .fold(0.0, f64::max)
}

/// Values in scientific notation, for the test's output.
fn sci(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:.2e}")).collect();
    format!("[{}]", items.join(", "))
}

fn observed_orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect()
}

/// Wind-off natural period of the rig.
fn period(section: &Section) -> f64 {
    2.0 * PI / section.wind_off_frequencies()[0]
}

/// The Dop853 plant reproduces the free damped spring to round-off at any macro step: its
/// accuracy does not depend on the coupling's step.
#[test]
fn ode_plant_reproduces_the_damped_spring_to_round_off() {
    let section = rig(0.05);
    let exact = spring_mass_damper(&section, 0.02, 0.0, 1.0);
    for steps_per_period in [8, 32, 128] {
        let dt = period(&section) / steps_per_period as f64;
        let h = release(
            Backend::Ode,
            &section,
            0.02,
            (0.0, 1.0),
            dt,
            3 * steps_per_period,
        );
        let e = max_error(&h, &exact, 0.02);
        println!("ode, {steps_per_period} steps per period: max error {e:.2e}");
        assert!(e < 1e-10, "{steps_per_period}: {e}");
    }
}

/// Rapier's symplectic Euler with explicit spring and damper forces is first order: halving
/// the step halves the error of the free damped response.
#[test]
fn rapier_plant_is_first_order() {
    let section = rig(0.05);
    let exact = spring_mass_damper(&section, 0.02, 0.0, 1.0);
    let errors: Vec<f64> = [50, 100, 200, 400]
        .iter()
        .map(|&n| {
            let dt = period(&section) / n as f64;
            max_error(
                &release(Backend::Rapier, &section, 0.02, (0.0, 1.0), dt, 3 * n),
                &exact,
                0.02,
            )
        })
        .collect();
    let orders = observed_orders(&errors);
    println!("rapier: errors {}, orders {orders:.3?}", sci(&errors));
    for p in &orders {
        assert!((p - 1.0).abs() < 0.1, "{orders:?}");
    }
    assert!(errors[1] < 0.05, "{errors:?}");
}

/// Under a time-varying load handed over at the step ends, the Dop853 plant is second order:
/// the linear interpolation of the load within each step is the only error left, which is
/// what limits the coupled runs. Rapier stays first order.
#[test]
fn load_ramp_makes_the_ode_plant_second_order() {
    let section = rig(0.02);
    let w = section.wind_off_frequencies()[0];
    // A moment of 1.3 times the rig's frequency, as large as the spring moment at 0.01 rad.
    let forcing = (0.01 * section.pitch_stiffness, 1.3 * w);
    let exact = spring_mass_damper(&section, 0.0, forcing.0, forcing.1);
    for (backend, expected) in [(Backend::Ode, 2.0), (Backend::Rapier, 1.0)] {
        let errors: Vec<f64> = [32, 64, 128, 256]
            .iter()
            .map(|&n| {
                let dt = period(&section) / n as f64;
                max_error(
                    &release(backend, &section, 0.0, forcing, dt, 3 * n),
                    &exact,
                    0.01,
                )
            })
            .collect();
        let orders = observed_orders(&errors);
        println!(
            "{backend:?} under the load ramp: errors {}, orders {orders:.3?}",
            sci(&errors)
        );
        for p in &orders {
            assert!((p - expected).abs() < 0.15, "{backend:?}: {orders:?}");
        }
    }
}

/// Frequency and damping ratio identified from each backend's free response against the
/// analytic ones: exact for Dop853; for rapier both errors fall at first order (symplectic
/// Euler's explicit damper: the discrete decay per step is `1 - 2 zeta omega dt`).
#[test]
fn identified_frequency_and_damping_match_the_spring() {
    let zeta = 0.05;
    let section = rig(zeta);
    let w = section.wind_off_frequencies()[0];
    let identify = |backend, n: usize| {
        let dt = period(&section) / n as f64;
        let h = release(backend, &section, 0.02, (0.0, 1.0), dt, 4 * n);
        let (t, x): (Vec<f64>, Vec<f64>) = h.into_iter().unzip();
        fit_damped_modes(&t, &x, 1).unwrap().modes[0]
    };
    let m = identify(Backend::Ode, 32);
    println!(
        "ode: omega {:.12} (exact {w:.12}), zeta {:.12}",
        m.frequency, m.damping_ratio
    );
    assert!((m.frequency / w - 1.0).abs() < 1e-9, "{m:?}");
    assert!((m.damping_ratio / zeta - 1.0).abs() < 1e-8, "{m:?}");

    let fits: Vec<_> = [100, 200, 400]
        .iter()
        .map(|&n| identify(Backend::Rapier, n))
        .collect();
    let frequency_errors: Vec<f64> = fits.iter().map(|m| (m.frequency / w - 1.0).abs()).collect();
    let damping_errors: Vec<f64> = fits
        .iter()
        .map(|m| (m.damping_ratio / zeta - 1.0).abs())
        .collect();
    let (pf, pd) = (
        observed_orders(&frequency_errors),
        observed_orders(&damping_errors),
    );
    println!(
        "rapier: frequency errors {} (orders {pf:.3?}), damping errors {} (orders {pd:.3?})",
        sci(&frequency_errors),
        sci(&damping_errors)
    );
    for p in pd.iter().chain(&pf) {
        assert!(
            (p - 1.0).abs() < 0.15,
            "orders: frequency {pf:?}, damping {pd:?}"
        );
    }
    assert!(frequency_errors[0] < 5e-3 && damping_errors[0] < 5e-3);
}

/// The typical section released in plunge and pitch oscillates at its two coupled
/// eigenfrequencies, the roots of `det(K - omega^2 M) = 0`: to round-off with Dop853, and with
/// rapier to an error that falls at second order.
#[test]
fn typical_section_oscillates_at_its_two_eigenfrequencies() {
    let model = RigidBodyModel::from_file(Path::new("models/pitch_plunge_section.toml")).unwrap();
    let section = model.section(V);
    let analytic = section.wind_off_frequencies();
    let p = section.plunge.unwrap();
    // Independent check of the analytic values: the eigenvalues of M^-1 K.
    let m = nalgebra::Matrix2::new(p.mass, -p.static_moment, -p.static_moment, section.inertia);
    let k = nalgebra::Matrix2::new(p.stiffness, 0.0, 0.0, section.pitch_stiffness);
    let mut eig: Vec<f64> = (m.try_inverse().unwrap() * k)
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|l| l.sqrt())
        .collect();
    eig.sort_by(f64::total_cmp);
    assert!(
        (eig[0] / analytic[0] - 1.0).abs() < 1e-12 && (eig[1] / analytic[1] - 1.0).abs() < 1e-12
    );

    let short = 2.0 * PI / analytic[1];
    let identify = |backend: Backend, n: usize| {
        let dt = short / n as f64;
        let start = SectionState {
            h: 2e-3,
            theta: 1e-3,
            ..SectionState::default()
        };
        let mut plant = backend.plant(section, start);
        let (mut t, mut theta) = (vec![0.0], vec![start.theta]);
        for i in 1..=8 * n {
            plant
                .step(&SectionLoads::default(), &SectionLoads::default(), dt)
                .unwrap();
            t.push(i as f64 * dt);
            theta.push(plant.state().theta);
        }
        let fit = fit_damped_modes(&t, &theta, 2).unwrap();
        [0, 1].map(|i| (fit.modes[i].frequency / analytic[i] - 1.0).abs())
    };
    let ode = identify(Backend::Ode, 32);
    println!("analytic {analytic:?}; ode relative errors {}", sci(&ode));
    // The release amplitude of 1e-3 leaves nonlinear terms of order 1e-6 in the exact equations.
    assert!(ode[0] < 1e-6 && ode[1] < 1e-6, "{ode:?}");
    let rapier: Vec<[f64; 2]> = [25, 50, 100]
        .iter()
        .map(|&n| identify(Backend::Rapier, n))
        .collect();
    for mode in 0..2 {
        let errors: Vec<f64> = rapier.iter().map(|e| e[mode]).collect();
        let orders = observed_orders(&errors);
        println!(
            "rapier mode {mode}: errors at 25, 50, 100 steps per short period {}, orders {orders:.3?}",
            sci(&errors)
        );
        assert!(errors[2] < 1e-3, "mode {mode}: {errors:?}");
        for p in &orders {
            assert!((p - 2.0).abs() < 0.3, "mode {mode}: {orders:?}");
        }
    }
}

/// A swing that would pass a stop ends on it, and the inelastic impact takes energy out: the
/// Dop853 plant clamps exactly at the step's end; rapier's joint limit lets the section
/// penetrate by a fraction of a degree (its position correction) at 200 steps per period.
#[test]
fn stops_hold_the_section() {
    let model = RigidBodyModel::from_file(Path::new("models/free_pitch_rig.toml")).unwrap();
    let section = model.section(V);
    // Released from 15 deg below rest, the free swing would reach 15 deg above rest, 5 deg
    // beyond the upper stop.
    let rest = section.rest_angle;
    let [low, high] = [rest - 15f64.to_radians(), rest + 10f64.to_radians()];
    let section = Section {
        stops: Some([low, high]),
        ..section
    };
    let x0 = low - rest;
    let dt = period(&section) / 200.0;
    for (backend, penetration) in [
        (Backend::Ode, 1e-12),
        (Backend::Rapier, 0.2f64.to_radians()),
    ] {
        let h = release(backend, &section, x0, (0.0, 1.0), dt, 400);
        let highest = h
            .iter()
            .map(|&(_, x)| x + section.rest_angle)
            .fold(f64::MIN, f64::max);
        let lowest = h
            .iter()
            .map(|&(_, x)| x + section.rest_angle)
            .fold(f64::MAX, f64::min);
        println!(
            "{backend:?}: theta in [{:.4}, {:.4}] deg, stops [{:.1}, {:.1}] deg",
            lowest.to_degrees(),
            highest.to_degrees(),
            low.to_degrees(),
            high.to_degrees()
        );
        assert!(
            highest <= high + penetration && lowest >= low - penetration,
            "{backend:?}"
        );
        // It reached the upper stop, and swings back less far than it started from.
        assert!(
            highest >= high - 1e-12,
            "{backend:?}: never reached the stop"
        );
        let last_swing = h[h.len() - 100..]
            .iter()
            .map(|&(_, x)| x.abs())
            .fold(0.0, f64::max);
        assert!(last_swing < x0.abs() - 0.01, "{backend:?}: {last_swing}");
    }
}

/// A quasi-steady pitching moment `Cm = Cm_alpha (alpha - alpha_0) + Cm_q q c / (2 V)`, without
/// memory: coupled to the rig, the exact motion is a damped oscillator with the stiffness
/// `K - q_inf Cm_alpha` and the damping `C - q_inf Cm_q c / (2 V)`.
struct QuasiSteadyMoment {
    alpha_0: f64,
    cm_alpha: f64,
    cm_q: f64,
}

impl AeroModel for QuasiSteadyMoment {
    fn step(&mut self, kin: &Kinematics, _dt: f64) -> Result<AeroLoads, AeroError> {
        Ok(AeroLoads {
            coefficients: ForceCoefficients {
                cl: 0.0,
                cd: 0.0,
                cm: self.cm_alpha * (kin.alpha - self.alpha_0) + self.cm_q * kin.q / (2.0 * kin.v),
            },
            derivatives: None,
        })
    }

    fn undo_step(&mut self) -> Result<(), AeroError> {
        Ok(())
    }
}

/// Frequency and damping ratio identified from the coupled release at `n` steps per period.
fn coupled_release(backend: Backend, n: usize, settings: CouplingSettings) -> (f64, f64, f64) {
    let section = rig(0.0);
    let aero = QuasiSteadyMoment {
        alpha_0: section.rest_angle,
        cm_alpha: -0.2,
        cm_q: -2.0,
    };
    let start = SectionState {
        theta: section.rest_angle + 1f64.to_radians(),
        ..SectionState::default()
    };
    let plant = backend.plant(section, start);
    let c0 = ForceCoefficients {
        cl: 0.0,
        cd: 0.0,
        cm: aero.cm_alpha * 1f64.to_radians(),
    };
    let mut coupling = Coupling::new(plant, aero, V, c0, settings);
    let dt = period(&section) / n as f64;
    let (mut t, mut theta, mut largest_correction) = (vec![0.0], vec![start.theta], 0.0f64);
    for _ in 0..3 * n {
        let s = coupling.step(dt).unwrap();
        t.push(s.t);
        theta.push(s.motion.state.theta);
        largest_correction = largest_correction.max(s.correction);
    }
    let m = fit_damped_modes(&t, &theta, 1).unwrap().modes[0];
    (m.frequency, m.damping_ratio, largest_correction)
}

/// The coupling's time accuracy: the identified frequency and damping ratio of the coupled
/// quasi-steady release converge to the exact ones at second order with the Dop853 plant
/// (predictor-corrector with linear load ramps) and at first order with rapier; converged
/// sub-iterations keep second order.
#[test]
fn coupling_is_second_order_with_the_ode_plant() {
    let section = rig(0.0);
    let q_inf = 0.5 * V * V;
    let stiffness = section.pitch_stiffness + q_inf * 0.2;
    let damping = q_inf * 2.0 / (2.0 * V);
    let w = (stiffness / section.inertia).sqrt();
    let zeta = damping / (2.0 * (stiffness * section.inertia).sqrt());
    for (backend, settings, expected) in [
        (Backend::Ode, CouplingSettings::default(), 2.0),
        (
            Backend::Ode,
            CouplingSettings {
                sub_iterations: 20,
                tolerance: 1e-13,
            },
            2.0,
        ),
        (Backend::Rapier, CouplingSettings::default(), 1.0),
    ] {
        let (largest_frequency_error, largest_damping_error) = match backend {
            Backend::Ode => (1e-4, 1e-3),
            Backend::Rapier => (1e-3, 0.05),
        };
        let runs: Vec<(f64, f64, f64)> = [16, 32, 64, 128]
            .iter()
            .map(|&n| coupled_release(backend, n, settings))
            .collect();
        let fe: Vec<f64> = runs.iter().map(|r| (r.0 / w - 1.0).abs()).collect();
        let de: Vec<f64> = runs.iter().map(|r| (r.1 / zeta - 1.0).abs()).collect();
        println!(
            "{backend:?}, {} sub-iterations: exact omega {w:.6}, zeta {zeta:.6}; frequency errors \
             {} (orders {:.3?}), damping errors {} (orders {:.3?}), largest \
             correction {:.1e}",
            settings.sub_iterations,
            sci(&fe),
            observed_orders(&fe),
            sci(&de),
            observed_orders(&de),
            runs.iter().map(|r| r.2).fold(0.0, f64::max)
        );
        for p in observed_orders(&de) {
            assert!((p - expected).abs() < 0.25, "{backend:?} damping: {de:?}");
        }
        if settings.sub_iterations > 0 {
            assert!(runs.iter().all(|r| r.2 <= 1e-13), "sub-iterations converge");
        }
        assert!(
            fe[3] < largest_frequency_error && de[3] < largest_damping_error,
            "{backend:?}: {fe:?} {de:?}"
        );
    }
}
