//! Range checks on a deserialized scenario.

use super::{GridConfig, InvalidValue, Scenario};

impl Scenario {
    /// Checks every value against the range its field documents: finite numbers, the Mach
    /// number in (0, 1), cell counts, spacings, the CFL ramp, a usable case name, a non-empty
    /// grid file path. Returns the first violation.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        let name = &self.case.name;
        if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
            return Err(InvalidValue {
                path: "case.name",
                value: format!("{name:?}"),
                allowed: "the case name names the output folder: it must be a non-empty file \
                          name without path separators"
                    .to_owned(),
            });
        }

        let flow = &self.flow;
        real(
            "flow.mach",
            flow.mach,
            flow.mach > 0.0 && flow.mach < 1.0,
            "the Mach number must lie in (0, 1)",
        )?;
        real(
            "flow.alpha_deg",
            flow.alpha_deg,
            flow.alpha_deg.abs() < 30.0,
            "the angle of attack must lie in (-30, 30) degrees",
        )?;
        real(
            "flow.gamma",
            flow.gamma,
            flow.gamma > 1.0,
            "the ratio of specific heats must be > 1",
        )?;

        let pivot = self.geometry.pivot;
        if !pivot.iter().all(|x| x.is_finite()) {
            return Err(InvalidValue {
                path: "geometry.pivot",
                value: format!("[{}, {}]", toml_float(pivot[0]), toml_float(pivot[1])),
                allowed: "the pivot coordinates (chords) must be finite numbers".to_owned(),
            });
        }

        match &self.grid {
            GridConfig::Generate(settings) => {
                count(
                    "grid.ni",
                    settings.ni,
                    settings.ni >= 16 && settings.ni % 2 == 0,
                    "the number of cells around the airfoil must be even and >= 16",
                )?;
                count(
                    "grid.nj",
                    settings.nj,
                    settings.nj >= 2,
                    "the number of cells from the wall to the far field must be >= 2",
                )?;
                real(
                    "grid.far_field_radius",
                    settings.far_field_radius,
                    settings.far_field_radius >= 2.0,
                    "the far-field radius must be >= 2 chords so that the far field lies \
                     outside the body",
                )?;
                let spacings = [
                    ("grid.wall_spacing", settings.wall_spacing),
                    ("grid.leading_edge_spacing", settings.leading_edge_spacing),
                    ("grid.trailing_edge_spacing", settings.trailing_edge_spacing),
                ];
                for (path, spacing) in spacings {
                    if let Some(h) = spacing {
                        real(path, h, h > 0.0, "a grid spacing must be > 0 (chords)")?;
                    }
                }
            }
            GridConfig::File(path) => {
                if path.as_os_str().is_empty() {
                    return Err(InvalidValue {
                        path: "grid.file",
                        value: "\"\"".to_owned(),
                        allowed: "the grid file path must not be empty".to_owned(),
                    });
                }
            }
        }

        let solver = &self.solver;
        real(
            "solver.cfl",
            solver.cfl,
            solver.cfl > 0.0,
            "the CFL number must be > 0",
        )?;
        real(
            "solver.cfl_max",
            solver.cfl_max,
            solver.cfl_max >= solver.cfl,
            &format!(
                "the largest CFL number must be >= solver.cfl = {}",
                solver.cfl
            ),
        )?;
        real(
            "solver.cfl_growth",
            solver.cfl_growth,
            solver.cfl_growth >= 1.0,
            "the CFL growth factor per iteration must be >= 1",
        )?;
        count(
            "solver.max_iterations",
            solver.max_iterations,
            solver.max_iterations > 0,
            "the iteration limit must be > 0",
        )?;
        real(
            "solver.residual_drop_orders",
            solver.residual_drop_orders,
            solver.residual_drop_orders > 0.0,
            "the residual drop must be > 0 orders of magnitude",
        )
    }
}

/// Requires `value` to be finite and `in_range` to hold.
fn real(path: &'static str, value: f64, in_range: bool, allowed: &str) -> Result<(), InvalidValue> {
    if value.is_finite() && in_range {
        return Ok(());
    }
    let allowed = if value.is_finite() {
        allowed.to_owned()
    } else {
        format!("not a finite number; {allowed}")
    };
    Err(InvalidValue {
        path,
        value: toml_float(value),
        allowed,
    })
}

/// Requires `in_range` to hold for the integer `value`.
fn count(
    path: &'static str,
    value: usize,
    in_range: bool,
    allowed: &str,
) -> Result<(), InvalidValue> {
    if in_range {
        Ok(())
    } else {
        Err(InvalidValue {
            path,
            value: value.to_string(),
            allowed: allowed.to_owned(),
        })
    }
}

/// `value` spelled as in TOML (`nan`, `inf`, `-inf` for the non-finite ones).
fn toml_float(value: f64) -> String {
    if value.is_nan() {
        "nan".to_owned()
    } else if value.is_infinite() {
        if value > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else {
        value.to_string()
    }
}
