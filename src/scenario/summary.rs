//! A human-readable account of a scenario's setup, as printed by `aerosens check`.

use std::fmt;

use super::{GridConfig, OGridSettings, Reconstruction, Scenario, SolverConfig};

impl fmt::Display for Scenario {
    /// Several lines, one per table: case, flow conditions, geometry, grid source and size,
    /// solver settings, outputs.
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
        writeln!(
            f,
            "geometry  {}, {}, pivot ({}, {}) chords",
            geometry.section, geometry.trailing_edge, geometry.pivot[0], geometry.pivot[1]
        )?;
        match &self.grid {
            GridConfig::Generate(settings) => write_generated_grid(f, settings)?,
            GridConfig::File(path) => writeln!(f, "grid      Plot3D file {}", path.display())?,
        }
        write_solver(f, &self.solver)?;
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
        match solver.krylov_dimension {
            0 => "LU-SGS".to_owned(),
            m => format!("Newton-GMRES({m}) preconditioned by LU-SGS"),
        }
    )?;
    let threads = match solver.threads {
        0 => "all cores".to_owned(),
        1 => "1 thread".to_owned(),
        n => format!("{n} threads"),
    };
    writeln!(
        f,
        "          stop after {} iterations or a density residual drop of {} orders; {threads}",
        solver.max_iterations, solver.residual_drop_orders
    )
}
