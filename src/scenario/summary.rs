//! A human-readable account of a scenario's setup, as printed by `aerosens check`.

use std::fmt;

use super::{
    GridConfig, MotionConfig, OGridSettings, Reconstruction, Scenario, SolverConfig, TimeScheme,
    TimeSpan, Unsteady,
};

impl fmt::Display for Scenario {
    /// Several lines, one per table: case, flow conditions, geometry, grid source and size,
    /// solver settings, the motion and time stepping of an unsteady run (or "steady"),
    /// outputs.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "case      {}", self.case.name)?;
        if !self.case.description.is_empty() {
            write!(f, ": {}", self.case.description)?;
        }
        let flow = &self.flow;
        writeln!(f)?;
        writeln!(
            f,
            "flow      M = {}, alpha = {} deg, gamma = {}",
            flow.mach, flow.alpha_deg, flow.gamma
        )?;
        let geometry = &self.geometry;
        match &geometry.coordinates {
            Some(path) => write!(f, "geometry  section from {}", path.display())?,
            None => write!(
                f,
                "geometry  {}, {}",
                geometry.section, geometry.trailing_edge
            )?,
        }
        writeln!(
            f,
            ", pivot ({}, {}) chords",
            geometry.pivot[0], geometry.pivot[1]
        )?;
        match &self.grid {
            GridConfig::Generate(settings) => write_generated_grid(f, settings)?,
            GridConfig::Square(settings) => writeln!(
                f,
                "grid      conformal square O-grid (Karman-Trefftz), {n} x {n} = {} cells, far \
                 field at {} chords (mean, about mid-chord)",
                settings.n as u128 * settings.n as u128,
                settings.far_field_radius,
                n = settings.n
            )?,
            GridConfig::File(path) => writeln!(f, "grid      Plot3D file {}", path.display())?,
        }
        write_solver(f, &self.solver)?;
        match (&self.unsteady, &self.free_response) {
            (Some(unsteady), _) => write_unsteady(f, unsteady, flow.mach)?,
            (None, Some(free)) => write!(f, "{free}")?,
            (None, None) => match &self.frequency_response {
                None => writeln!(f, "motion    none: steady run")?,
                Some(fr) => {
                    let ks: Vec<String> = fr.k.iter().map(|k| k.to_string()).collect();
                    let symbol = match fr.time_discrete {
                        None => "exact time derivative".to_owned(),
                        Some(t) => format!("BDF2 symbol, {} steps per period", t.steps_per_period),
                    };
                    writeln!(
                        f,
                        "motion    frequency response about the steady flow: k = [{}], {symbol}, \
                         tolerance {:e}{}",
                        ks.join(", "),
                        fr.tolerance,
                        if fr.taylor {
                            ", with the Taylor model"
                        } else {
                            ""
                        }
                    )?
                }
            },
        }
        let yes_no = |on: bool| if on { "yes" } else { "no" };
        write!(
            f,
            "output    VTK fields: {}, PNG plots: {}",
            yes_no(self.output.vtk),
            yes_no(self.output.plots)
        )
    }
}

fn write_generated_grid(f: &mut fmt::Formatter<'_>, settings: &OGridSettings) -> fmt::Result {
    writeln!(
        f,
        "grid      generated O-grid, {} x {} = {} cells, far field at {} chords",
        settings.ni,
        settings.nj,
        settings.ni as u128 * settings.nj as u128,
        settings.far_field_radius
    )?;
    let spacing =
        |value: Option<f64>| value.map_or("(generator default)".to_owned(), |h| h.to_string());
    writeln!(
        f,
        "          spacings (chords): wall {}, leading edge {}, trailing edge {}",
        spacing(settings.wall_spacing),
        spacing(settings.leading_edge_spacing),
        spacing(settings.trailing_edge_spacing)
    )
}

fn write_solver(f: &mut fmt::Formatter<'_>, solver: &SolverConfig) -> fmt::Result {
    write!(
        f,
        "solver    {} flux, {} reconstruction",
        solver.flux, solver.reconstruction
    )?;
    if solver.reconstruction == Reconstruction::Muscl {
        write!(f, " (limiter threshold K = {})", solver.limiter_threshold)?;
    }
    if solver.reconstruction == Reconstruction::Muscl && solver.first_order_iterations > 0 {
        write!(
            f,
            " after {} first-order iterations",
            solver.first_order_iterations
        )?;
    }
    let vortex = if solver.vortex_correction {
        "on"
    } else {
        "off"
    };
    writeln!(f, ", far-field vortex correction {vortex}")?;
    writeln!(
        f,
        "          CFL {} growing x{} per iteration up to {}, {}",
        solver.cfl,
        solver.cfl_growth,
        solver.cfl_max,
        {
            let sweeps = match solver.preconditioner {
                super::Preconditioner::LineGaussSeidel => "line Gauss-Seidel",
                super::Preconditioner::BlockGaussSeidel => "block Gauss-Seidel",
                super::Preconditioner::LuSgs => "LU-SGS",
            };
            let cycle = match (solver.preconditioner, solver.coarse_levels) {
                (super::Preconditioner::LuSgs, _) | (_, 0) => String::new(),
                (_, levels) => format!(" (steady: in a V-cycle over up to {levels} coarse levels)"),
            };
            match solver.krylov_dimension {
                0 => format!("{sweeps} sweeps"),
                m => format!("Newton-GMRES({m}) preconditioned by {sweeps}{cycle}"),
            }
        }
    )?;
    let threads = match solver.threads {
        0 => "all cores".to_owned(),
        1 => "1 thread".to_owned(),
        n => format!("{n} threads"),
    };
    writeln!(
        f,
        "          stop after {} iterations, a density residual drop of {} orders, or {} \
         iterations without progress at the largest CFL; {threads}",
        solver.max_iterations, solver.residual_drop_orders, solver.stall_iterations
    )
}

fn write_unsteady(f: &mut fmt::Formatter<'_>, unsteady: &Unsteady, mach: f64) -> fmt::Result {
    match &unsteady.motion {
        MotionConfig::Pitch(harmonic) | MotionConfig::Plunge(harmonic) => {
            let how = match unsteady.motion {
                MotionConfig::Pitch(_) => "pitch about the pivot (q = alpha_dot)",
                _ => "plunge at fixed attitude (q = 0)",
            };
            writeln!(
                f,
                "motion    {how}: alpha = {} + {} sin(omega t) deg, k = {}",
                harmonic.alpha0_deg, harmonic.alpha1_deg, harmonic.k
            )?;
            writeln!(
                f,
                "          omega = {:.6} rad per unit time, period {:.4} (time unit c/a_inf)",
                harmonic.omega(mach),
                harmonic.period(mach)
            )?;
        }
        MotionConfig::Ramp(ramp) => {
            let how = if ramp.pitching {
                "pitch ramp (q = alpha_dot)"
            } else {
                "plunge ramp (q = 0)"
            };
            writeln!(
                f,
                "motion    {how}: alpha from {} to {} deg over {} (time units c/a_inf)",
                ramp.alpha_start_deg, ramp.alpha_end_deg, ramp.duration
            )?;
        }
        MotionConfig::History(history) => writeln!(
            f,
            "motion    tabulated history from {}",
            history.file.display()
        )?,
    }
    let time = &unsteady.time;
    write!(f, "time      {}, ", time.scheme)?;
    match time.span {
        TimeSpan::Periodic {
            periods,
            steps_per_period,
        } => write!(f, "{periods} periods of {steps_per_period} steps")?,
        TimeSpan::Stepped { duration, .. } => match duration {
            Some(duration) => write!(f, "up to t = {duration}")?,
            None => f.write_str("up to the history's last time")?,
        },
    }
    if let Some(dt) = unsteady.time_step(mach) {
        write!(f, ", dt = {dt:.6}")?;
    }
    writeln!(f)?;
    if time.scheme == TimeScheme::Bdf2 {
        writeln!(
            f,
            "          per step at most {} inner iterations or an inner residual drop of {} \
             orders",
            time.inner_iterations, time.inner_drop_orders
        )?;
    }
    let every = |steps: usize| match steps {
        0 => "never".to_owned(),
        1 => "every step".to_owned(),
        n => format!("every {n} steps"),
    };
    writeln!(
        f,
        "          checkpoints {}, VTK snapshots {}",
        every(time.checkpoint_every),
        every(time.vtk_every)
    )
}
