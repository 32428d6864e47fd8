//! The tables of a scenario file, as serde types.
//!
//! Every table rejects unknown keys. Optional keys carry their default through
//! `#[serde(default)]`; each field's doc comment states the default and the allowed range, which
//! [`Scenario::validate`](super::Scenario::validate) enforces after deserialization.

use std::fmt;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::geometry::NacaDesignation;
use crate::sensitivity::TangentSettings;
use crate::time::SteadySettings;

/// `[case]`: what the run is called.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseConfig {
    /// Case name (required). Names the default output folder `out/<name>`, so it must be a
    /// non-empty file name without path separators.
    pub name: String,
    /// Free-text description (optional, default empty).
    #[serde(default)]
    pub description: String,
}

/// `[flow]`: free-stream conditions.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowConfig {
    /// Free-stream Mach number `M_inf` (required), `0.1 <= M < 1`: the scheme has no low-Mach
    /// preconditioning, and below 0.1 its numerical dissipation swamps the flow.
    pub mach: f64,
    /// Angle of attack in degrees (required), positive nose up, `|alpha| < 30`: the angle of a
    /// steady run. An unsteady run starts from the angle of its `[motion]` at `t = 0` instead
    /// (the key stays required so that every scenario also describes a steady case).
    pub alpha_deg: f64,
    /// Ratio of specific heats; default 1.4, must be `> 1`.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
}

fn default_gamma() -> f64 {
    1.4
}

/// `[geometry]`: the airfoil section and the moment reference point.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeometryConfig {
    /// Section: a NACA four-digit `"nacamptt"` (`"naca0012"`, `"naca2412"`) or standard
    /// five-digit `"nacaLP0tt"` (`"naca23012"`) designation, or `"file"` for the coordinate file
    /// `coordinates`; default `"naca0012"`.
    pub section: SectionChoice,
    /// Airfoil coordinate file (Selig or Lednicer format, detected) of `section = "file"`, and
    /// only then; a relative path in a scenario file is resolved against the folder of that file
    /// when the scenario is loaded.
    pub coordinates: Option<PathBuf>,
    /// Trailing-edge closure of a NACA section; default [`TrailingEdge::Sharp`]. A coordinate
    /// file's trailing edge is its own.
    pub trailing_edge: TrailingEdge,
    /// Moment reference point (pivot) `[x, y]` in chords from the leading edge, finite; default
    /// the quarter chord `[0.25, 0.0]`.
    pub pivot: [f64; 2],
}

impl Default for GeometryConfig {
    fn default() -> Self {
        Self {
            section: SectionChoice::Naca(NacaDesignation::FourDigit {
                camber: 0,
                position: 0,
                thickness: 12,
            }),
            coordinates: None,
            trailing_edge: TrailingEdge::Sharp,
            pivot: [0.25, 0.0],
        }
    }
}

/// The section of `[geometry]`, written in a scenario as its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(try_from = "String")]
pub enum SectionChoice {
    /// A NACA section from its equations.
    Naca(NacaDesignation),
    /// The section through the points of `geometry.coordinates`.
    File,
}

impl TryFrom<String> for SectionChoice {
    type Error = String;

    fn try_from(name: String) -> Result<Self, String> {
        if name == "file" {
            return Ok(Self::File);
        }
        let expected = "expected a NACA four-digit name \"nacamptt\" (\"naca0012\", \"naca2412\"), a \
                        standard five-digit one \"nacaLP0tt\" (\"naca23012\"), or \"file\" with \
                        geometry.coordinates";
        if !name.to_ascii_lowercase().starts_with("naca") {
            return Err(format!("`{name}` is not a section: {expected}"));
        }
        NacaDesignation::parse(&name)
            .map(Self::Naca)
            .map_err(|e| format!("{e}; {expected}"))
    }
}

impl fmt::Display for SectionChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Naca(designation) => designation.fmt(f),
            Self::File => f.write_str("section from a coordinate file"),
        }
    }
}

/// How the trailing edge of a NACA four-digit section is closed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrailingEdge {
    /// The original equation (last coefficient -0.1015), extended to its sharp closure at
    /// x = 1.00893 and scaled to unit chord.
    Sharp,
    /// The modified equation (last coefficient -0.1036) that closes at x = 1.
    Closed,
}

impl fmt::Display for TrailingEdge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Sharp => "sharp trailing edge (original equation, extended)",
            Self::Closed => "closed trailing edge (-0.1036 variant)",
        })
    }
}

/// `[grid]`: where the grid comes from: one of the two generated families (`grid.family`), or a
/// Plot3D file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "GridTable")]
pub enum GridConfig {
    /// Generate an O-grid around the section by hyperbolic marching (`family = "o-grid"`, the
    /// default: the table holds its fields, or nothing).
    Generate(OGridSettings),
    /// Generate the conformal square O-grid of a grid-convergence family (`family = "square"`,
    /// with `n` and `far_field_radius`).
    Square(SquareGridSettings),
    /// Read a Plot3D grid (the table holds `file` only). A relative path in a scenario file is
    /// resolved against the folder of that file when the scenario is loaded.
    File(PathBuf),
}

impl Default for GridConfig {
    fn default() -> Self {
        Self::Generate(OGridSettings::default())
    }
}

/// Settings of the O-grid generator. The optional spacings are left to the generator's own
/// defaults when absent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OGridSettings {
    /// Cells around the airfoil (`grid.ni`); default 300, even, `>= 16`.
    pub ni: usize,
    /// Cells from the wall to the far field (`grid.nj`); default 100, `>= 2`.
    pub nj: usize,
    /// Far-field radius in chords (`grid.far_field_radius`); default 50, `>= 2` so that the far
    /// field lies outside the body.
    pub far_field_radius: f64,
    /// First cell height at the wall in chords (`grid.wall_spacing`), `> 0`; optional, default
    /// `0.002 * 100 / nj` (0.002 on 300 x 100: every default spacing scales with the counts).
    pub wall_spacing: Option<f64>,
    /// Cell length along the surface at the leading edge in chords
    /// (`grid.leading_edge_spacing`), `> 0`; optional, default `0.002 * 300 / ni`.
    pub leading_edge_spacing: Option<f64>,
    /// Cell length along the surface at the trailing edge in chords
    /// (`grid.trailing_edge_spacing`), `> 0`; optional, default `0.002 * 300 / ni`.
    pub trailing_edge_spacing: Option<f64>,
}

impl Default for OGridSettings {
    fn default() -> Self {
        Self {
            ni: 300,
            nj: 100,
            far_field_radius: 50.0,
            wall_spacing: None,
            leading_edge_spacing: None,
            trailing_edge_spacing: None,
        }
    }
}

/// Settings of the conformal square grid (`grid.family = "square"`, see
/// [`crate::geometry::conformal`]): `n x n` cells of aspect ratio about one, the grid of `n / 2`
/// exactly every other line of the grid of `n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquareGridSettings {
    /// Cells each way, around the airfoil and outward (`grid.n`); default 256, even, 16 to
    /// 2048.
    pub n: usize,
    /// Mean distance of the far field from mid-chord in chords (`grid.far_field_radius`);
    /// default 150, `>= 2`.
    pub far_field_radius: f64,
}

impl Default for SquareGridSettings {
    fn default() -> Self {
        Self {
            n: 256,
            far_field_radius: 150.0,
        }
    }
}

/// The generated grid families of `grid.family`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum GridFamily {
    /// `"o-grid"`: hyperbolic marching, [`OGridSettings`].
    OGrid,
    /// `"square"`: the conformal square grid, [`SquareGridSettings`].
    Square,
}

/// The `[grid]` table as written, before the choice between generator and file is made.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GridTable {
    family: Option<GridFamily>,
    n: Option<usize>,
    ni: Option<usize>,
    nj: Option<usize>,
    far_field_radius: Option<f64>,
    wall_spacing: Option<f64>,
    leading_edge_spacing: Option<f64>,
    trailing_edge_spacing: Option<f64>,
    file: Option<PathBuf>,
}

/// The names of the keys of `keys` that are present.
fn present<'a>(keys: &[(&'a str, bool)]) -> Vec<&'a str> {
    keys.iter()
        .filter_map(|&(name, given)| given.then_some(name))
        .collect()
}

impl TryFrom<GridTable> for GridConfig {
    type Error = String;

    fn try_from(table: GridTable) -> Result<Self, String> {
        let o_grid_fields = [
            ("ni", table.ni.is_some()),
            ("nj", table.nj.is_some()),
            ("wall_spacing", table.wall_spacing.is_some()),
            ("leading_edge_spacing", table.leading_edge_spacing.is_some()),
            (
                "trailing_edge_spacing",
                table.trailing_edge_spacing.is_some(),
            ),
        ];
        let generator_fields: Vec<&str> = present(&[
            ("family", table.family.is_some()),
            ("n", table.n.is_some()),
            ("far_field_radius", table.far_field_radius.is_some()),
        ])
        .into_iter()
        .chain(present(&o_grid_fields))
        .collect();
        if let Some(file) = table.file {
            if !generator_fields.is_empty() {
                return Err(format!(
                    "`file` cannot be combined with the generator fields `{}`: give either a \
                     grid file or generator settings",
                    generator_fields.join("`, `")
                ));
            }
            return Ok(Self::File(file));
        }
        match table.family.unwrap_or(GridFamily::OGrid) {
            GridFamily::Square => {
                let given = present(&o_grid_fields);
                if !given.is_empty() {
                    return Err(format!(
                        "`{}` applies to the o-grid family only; family = \"square\" takes `n` \
                         (cells each way) and `far_field_radius`",
                        given.join("`, `")
                    ));
                }
                let defaults = SquareGridSettings::default();
                Ok(Self::Square(SquareGridSettings {
                    n: table.n.unwrap_or(defaults.n),
                    far_field_radius: table.far_field_radius.unwrap_or(defaults.far_field_radius),
                }))
            }
            GridFamily::OGrid => {
                if table.n.is_some() {
                    return Err(
                        "`n` applies to family = \"square\" only; the o-grid family takes `ni` \
                         and `nj`"
                            .to_owned(),
                    );
                }
                let defaults = OGridSettings::default();
                Ok(Self::Generate(OGridSettings {
                    ni: table.ni.unwrap_or(defaults.ni),
                    nj: table.nj.unwrap_or(defaults.nj),
                    far_field_radius: table.far_field_radius.unwrap_or(defaults.far_field_radius),
                    wall_spacing: table.wall_spacing,
                    leading_edge_spacing: table.leading_edge_spacing,
                    trailing_edge_spacing: table.trailing_edge_spacing,
                }))
            }
        }
    }
}

/// `[solver]`: numerics and the steady pseudo-time iteration.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// Numerical flux; default [`Flux::Hll`].
    pub flux: Flux,
    /// Face reconstruction; default [`Reconstruction::Muscl`].
    pub reconstruction: Reconstruction,
    /// The constant `K` of the limiter threshold `(K h)^3` for cells of size `h`
    /// (Venkatakrishnan's scaling): differences of smooth flow pass unlimited; default 1,
    /// `>= 0` (0: the plain van Albada limiter).
    pub limiter_threshold: f64,
    /// Far-field point-vortex correction of the far-field state; default `true`.
    pub vortex_correction: bool,
    /// The ghost cell behind the wall for the reconstruction; default [`WallGhost::Mirror`].
    pub wall_ghost: WallGhost,
    /// CFL number of the first iteration; default 10, `> 0`.
    pub cfl: f64,
    /// Largest CFL number the ramp reaches; default 5000, `>= cfl`.
    pub cfl_max: f64,
    /// Factor the CFL number grows by per iteration; default 3, `>= 1`.
    pub cfl_growth: f64,
    /// Iteration limit; default 5000, 1 to 1e6 ([`limits`](super::limits)).
    pub max_iterations: usize,
    /// Stop when the density residual has dropped this many orders of magnitude from its
    /// first value; default 10, `> 0`.
    pub residual_drop_orders: f64,
    /// Iterations at the largest CFL number without a 0.1-order gain after which the steady
    /// iteration counts as stalled and stops (reported NOT converged); default 50, 0 = never.
    pub stall_iterations: usize,
    /// Iterations run first order before switching to the configured reconstruction; default 0.
    pub first_order_iterations: usize,
    /// Whether a tangent, frequency-domain or time-accurate solve may start from a steady
    /// state that did not reach `residual_drop_orders` (`solver.allow_unconverged_start`);
    /// default `false`: such a run stops with exit status 1 naming this key.
    pub allow_unconverged_start: bool,
    /// Krylov vectors of each Newton-GMRES step; default 20, at most 500. 0 makes every
    /// iteration a single LU-SGS sweep pair.
    pub krylov_dimension: usize,
    /// Preconditioner of the Newton-GMRES steps; default [`Preconditioner::LineGaussSeidel`].
    pub preconditioner: Preconditioner,
    /// Coarse levels of the multigrid V-cycle of that preconditioner in a steady solve, at
    /// most (0: the sweep alone; time steps always sweep alone; not used by LU-SGS);
    /// default 2, at most 16.
    pub coarse_levels: usize,
    /// Worker threads; default 0, meaning all cores; at most 1024.
    pub threads: usize,
}

impl Default for SolverConfig {
    /// The iteration defaults are those of the solver itself, [`SteadySettings::default`].
    fn default() -> Self {
        let steady = SteadySettings::default();
        Self {
            flux: Flux::Hll,
            reconstruction: Reconstruction::Muscl,
            limiter_threshold: crate::flow::reconstruction::DEFAULT_LIMITER_THRESHOLD,
            vortex_correction: true,
            wall_ghost: WallGhost::Mirror,
            cfl: steady.cfl,
            cfl_max: steady.cfl_max,
            cfl_growth: steady.cfl_growth,
            max_iterations: steady.max_iterations,
            residual_drop_orders: steady.residual_drop_orders,
            stall_iterations: steady.stall_iterations,
            first_order_iterations: steady.first_order_iterations,
            allow_unconverged_start: false,
            krylov_dimension: steady.krylov_dimension,
            preconditioner: match steady.preconditioner {
                crate::time::Preconditioner::LineGaussSeidel => Preconditioner::LineGaussSeidel,
                crate::time::Preconditioner::BlockGaussSeidel => Preconditioner::BlockGaussSeidel,
                crate::time::Preconditioner::LuSgs => Preconditioner::LuSgs,
            },
            coarse_levels: steady.coarse_levels,
            threads: 0,
        }
    }
}

/// Preconditioner of the implicit iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preconditioner {
    /// Symmetric line Gauss-Seidel with the first-order block Jacobian, each wall-normal
    /// grid line solved exactly.
    LineGaussSeidel,
    /// Symmetric point Gauss-Seidel with the first-order block Jacobian.
    BlockGaussSeidel,
    /// LU-SGS (scalar diagonal, no stored Jacobian).
    LuSgs,
}

/// The ghost cell behind the wall (`solver.wall_ghost`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallGhost {
    /// The mirror image of the first cell (the paper's and the default).
    Mirror,
    /// Density, pressure and tangential velocity extrapolated linearly from the first two
    /// cells, the normal velocity mirrored: the limiter then sees no extremum at the wall.
    Extrapolated,
}

/// Numerical flux at a cell face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Flux {
    /// Harten-Lax-van Leer two-wave flux.
    Hll,
    /// HLL with the contact wave restored (Toro's HLLC).
    Hllc,
    /// HLL with the entropy and shear waves restored (Einfeldt's HLLEM).
    Hllem,
}

impl fmt::Display for Flux {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Hll => "HLL",
            Self::Hllc => "HLLC",
            Self::Hllem => "HLLEM",
        })
    }
}

/// Reconstruction of the face states from the cell averages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reconstruction {
    /// Limited piecewise-linear (MUSCL with the van Albada limiter), second order.
    Muscl,
    /// Piecewise constant, first order.
    FirstOrder,
}

impl fmt::Display for Reconstruction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Muscl => "MUSCL",
            Self::FirstOrder => "first order",
        })
    }
}

/// `[sensitivities]`: the tangent equations for the five motion parameters, which give the
/// stability derivatives (docs/design.md sections 5 and 6). Off, they cost nothing.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensitivityConfig {
    /// Solve the tangents and write the derivatives; default `false`. Needs the implicit
    /// scheme `time.scheme = "bdf2"` in an unsteady run.
    pub enabled: bool,
    /// Defect of each tangent equation of a time step (per unit area) relative to its
    /// forcing at which a solve stops; default 1e-3, in `(0, 1)`.
    pub tolerance: f64,
    /// The same for the steady tangents that start a maneuver or end a steady run
    /// (`sensitivities.steady_tolerance`); default 1e-8, in `(0, 1)`.
    pub steady_tolerance: f64,
    /// Krylov vectors per GMRES cycle of the tangent solve; default 60, 1 to 500.
    pub krylov_dimension: usize,
    /// GMRES cycles per solve at most; default 50, 1 to 1000.
    pub max_cycles: usize,
    /// After a forced pitching run, also run the pure plunge with the same angle-of-attack law
    /// (q = 0) and predict its Cl(t), Cm(t) from the pitching run's derivatives: the check that
    /// `alpha_dot` and `q` are separated (docs/design.md section 8, rung 7); default `false`. Needs
    /// `[motion] kind = "pitch"` with `periods` and `steps_per_period`.
    pub plunge_cross_check: bool,
}

impl Default for SensitivityConfig {
    /// The solver's own defaults, [`TangentSettings::default`].
    fn default() -> Self {
        let t = TangentSettings::default();
        Self {
            enabled: false,
            tolerance: t.tolerance,
            steady_tolerance: t.steady_tolerance,
            krylov_dimension: t.krylov_dimension,
            max_cycles: t.max_cycles,
            plunge_cross_check: false,
        }
    }
}

impl SensitivityConfig {
    /// The tangent-solver settings, `None` when off.
    pub fn settings(&self) -> Option<TangentSettings> {
        self.enabled.then_some(self.solver_settings())
    }

    /// The tangent-solver settings of the table, whether or not the sensitivities are on.
    pub fn solver_settings(&self) -> TangentSettings {
        TangentSettings {
            tolerance: self.tolerance,
            steady_tolerance: self.steady_tolerance,
            krylov_dimension: self.krylov_dimension,
            max_cycles: self.max_cycles,
            ..TangentSettings::default()
        }
    }
}

/// `[output]`: which optional outputs to write.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Write VTK flow fields; default `true`.
    pub vtk: bool,
    /// Write PNG plots; default `true`.
    pub plots: bool,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            vtk: true,
            plots: true,
        }
    }
}

/// `[motion]`: the prescribed motion of an unsteady run, chosen by the table's `kind`
/// (`"pitch"`, `"plunge"`, `"ramp"`, `"history"`); the other keys are the fields of that kind
/// and keys of another kind are rejected as unknown. Absent: a steady run.
///
/// An unsteady run starts from the converged steady flow at the motion's angle of attack at
/// `t = 0`; `flow.alpha_deg` is still required but not used for it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionConfig {
    /// `kind = "pitch"`: wind-tunnel pitching about the pivot, `alpha = theta`, `q = alpha_dot`
    /// (no frame acceleration at constant speed).
    Pitch(HarmonicMotion),
    /// `kind = "plunge"`: the same angle-of-attack law produced by plunging at a fixed
    /// attitude, `q = 0` (the frame accelerates, `a0 = -V alpha_dot n_L`).
    Plunge(HarmonicMotion),
    /// `kind = "ramp"`: the angle of attack moves from one value to another and then stays.
    Ramp(RampMotion),
    /// `kind = "history"`: a tabulated motion read from a CSV file.
    History(HistoryMotion),
}

impl MotionConfig {
    /// The `kind` as written in a scenario.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Pitch(_) => "pitch",
            Self::Plunge(_) => "plunge",
            Self::Ramp(_) => "ramp",
            Self::History(_) => "history",
        }
    }

    /// The harmonic law of the periodic kinds (pitch, plunge); `None` for ramp and history.
    pub fn harmonic(&self) -> Option<&HarmonicMotion> {
        match self {
            Self::Pitch(harmonic) | Self::Plunge(harmonic) => Some(harmonic),
            Self::Ramp(_) | Self::History(_) => None,
        }
    }
}

/// A harmonic angle-of-attack law `alpha(t) = alpha0 + alpha1 sin(omega t)` with
/// `omega = 2 V k / c` (docs/design.md section 1; c = 1, V = `flow.mach`, t in `c / a_inf`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicMotion {
    /// Mean angle of attack in degrees (required), finite, with `|alpha0| + |alpha1| < 30`.
    pub alpha0_deg: f64,
    /// Amplitude in degrees (required), finite, may be 0 (a negative amplitude reverses the
    /// phase).
    pub alpha1_deg: f64,
    /// Reduced frequency `k = omega c / (2 V)` (required), `0.001 <= k <= 10`.
    pub k: f64,
}

impl HarmonicMotion {
    /// Angular frequency `omega = 2 V k / c` in rad per time unit `c / a_inf`, at speed `v`
    /// (the Mach number).
    pub fn omega(&self, v: f64) -> f64 {
        2.0 * v * self.k
    }

    /// Period `T = 2 pi / omega = pi c / (V k)` in time units `c / a_inf`, at speed `v`.
    pub fn period(&self, v: f64) -> f64 {
        std::f64::consts::PI / (v * self.k)
    }
}

/// A ramp of the angle of attack from `alpha_start_deg` at `t = 0` to `alpha_end_deg` at
/// `t = duration`, held afterwards (the shape in between is the maneuver's).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RampMotion {
    /// Angle of attack at the start, degrees (required), finite, `|alpha| < 30`.
    pub alpha_start_deg: f64,
    /// Angle of attack at the end, degrees (required), finite, `|alpha| < 30`.
    pub alpha_end_deg: f64,
    /// Ramp duration in time units `c / a_inf` (required), finite, `> 0`.
    pub duration: f64,
    /// `true` (default): a pitch ramp, `q = alpha_dot`; `false`: a plunge ramp, `q = 0`.
    #[serde(default = "default_pitching")]
    pub pitching: bool,
}

fn default_pitching() -> bool {
    true
}

/// A tabulated motion.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistoryMotion {
    /// CSV file with the columns `t, alpha_deg, theta_deg` and optionally `v` (required,
    /// non-empty). A relative path in a scenario file is resolved against the folder of that
    /// file when the scenario is loaded. The file itself is read and checked by
    /// [`read_inputs`](crate::driver::setup::read_inputs) (for `run`, `check` and `fmu`), not
    /// by the scenario layer; its angles of attack must lie in (-30, 30) degrees.
    pub file: PathBuf,
}

/// Physical-time integrator of an unsteady run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeScheme {
    /// Second-order backward differences with implicit dual (pseudo-) time stepping.
    Bdf2,
    /// Explicit three-stage strong-stability-preserving Runge-Kutta (Shu-Osher), the reference
    /// for the implicit scheme.
    Ssprk3,
}

impl fmt::Display for TimeScheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Bdf2 => "BDF2 dual time stepping",
            Self::Ssprk3 => "explicit SSP-RK3",
        })
    }
}

/// `[time]`, resolved against the motion: how far and in which steps an unsteady run goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeConfig {
    /// Integrator (`time.scheme`); default [`TimeScheme::Bdf2`].
    pub scheme: TimeScheme,
    /// Length of the run and its time step.
    pub span: TimeSpan,
    /// Largest number of pseudo-time (Newton) iterations per physical step
    /// (`time.inner_iterations`), bdf2 only; default 30, 1 to 1000.
    pub inner_iterations: usize,
    /// Inner residual drop in orders of magnitude that ends a physical step
    /// (`time.inner_drop_orders`), bdf2 only; default 3, finite, `> 0`.
    pub inner_drop_orders: f64,
    /// Steps between checkpoints (`time.checkpoint_every`); default 50, 0 = none.
    pub checkpoint_every: usize,
    /// Steps between VTK snapshots (`time.vtk_every`); default 0 = none.
    pub vtk_every: usize,
}

/// Default of [`TimeConfig::inner_iterations`].
pub(super) const DEFAULT_INNER_ITERATIONS: usize = 30;
/// Default of [`TimeConfig::inner_drop_orders`].
pub(super) const DEFAULT_INNER_DROP_ORDERS: f64 = 3.0;
/// Default of [`TimeConfig::checkpoint_every`].
pub(super) const DEFAULT_CHECKPOINT_EVERY: usize = 50;
/// Default number of periods of a periodic motion.
pub(super) const DEFAULT_PERIODS: f64 = 3.0;
/// Default number of steps per period of a periodic motion.
pub(super) const DEFAULT_STEPS_PER_PERIOD: usize = 128;
/// Default physical time step of a non-periodic motion.
pub(super) const DEFAULT_DT: f64 = 0.1;
/// Time a ramp run goes on after the ramp has ended, by default.
pub(super) const DEFAULT_RAMP_SETTLING: f64 = 50.0;

/// How long an unsteady run goes and in which steps; which form applies follows from the
/// motion's kind, and `[time]` keys of the other form are rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeSpan {
    /// Periodic motions (pitch, plunge): whole or fractional periods of equal steps,
    /// `dt = T / steps_per_period`.
    Periodic {
        /// Number of periods (`time.periods`); default 3, finite, `> 0`, with
        /// `periods * steps_per_period` from 1 to 1e6 steps.
        periods: f64,
        /// Steps per period (`time.steps_per_period`); default 128, `>= 4`.
        steps_per_period: usize,
    },
    /// Non-periodic motions (ramp, history): a fixed step up to a total time.
    Stepped {
        /// Physical time step in `c / a_inf` (`time.dt`); default 0.1, finite, `> 0`.
        dt: f64,
        /// Total time in `c / a_inf` (`time.duration`), finite, `> 0`, at most 1e6 steps.
        /// Default for a ramp: its duration plus 50; for a history, `None`: the whole steps
        /// that end on or before the history's last time.
        duration: Option<f64>,
    },
}

/// An unsteady run: `[motion]` and `[time]` (the latter defaulted when absent).
#[derive(Debug, Clone, PartialEq)]
pub struct Unsteady {
    /// `[motion]`.
    pub motion: MotionConfig,
    /// `[time]`, resolved against the motion.
    pub time: TimeConfig,
}

impl Unsteady {
    /// The physical time step at speed `v` (the Mach number): `T / steps_per_period` for a
    /// periodic motion, `time.dt` otherwise. `None` if a periodic span is paired with a
    /// non-periodic motion, which a loaded scenario never is.
    pub fn time_step(&self, v: f64) -> Option<f64> {
        match (self.time.span, self.motion.harmonic()) {
            (
                TimeSpan::Periodic {
                    steps_per_period, ..
                },
                Some(harmonic),
            ) => Some(harmonic.period(v) / steps_per_period as f64),
            (TimeSpan::Stepped { dt, .. }, _) => Some(dt),
            (TimeSpan::Periodic { .. }, None) => None,
        }
    }
}

/// The `[time]` table as written, before it is resolved against the motion.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TimeTable {
    #[serde(default = "default_scheme")]
    pub scheme: TimeScheme,
    pub periods: Option<f64>,
    pub steps_per_period: Option<usize>,
    pub dt: Option<f64>,
    pub duration: Option<f64>,
    pub inner_iterations: Option<usize>,
    pub inner_drop_orders: Option<f64>,
    #[serde(default = "default_checkpoint_every")]
    pub checkpoint_every: usize,
    #[serde(default)]
    pub vtk_every: usize,
}

fn default_scheme() -> TimeScheme {
    TimeScheme::Bdf2
}

fn default_checkpoint_every() -> usize {
    DEFAULT_CHECKPOINT_EVERY
}

impl Default for TimeTable {
    fn default() -> Self {
        Self {
            scheme: default_scheme(),
            periods: None,
            steps_per_period: None,
            dt: None,
            duration: None,
            inner_iterations: None,
            inner_drop_orders: None,
            checkpoint_every: DEFAULT_CHECKPOINT_EVERY,
            vtk_every: 0,
        }
    }
}

/// `[frequency_response]`: the linear response of the loads to harmonic pitching and plunging
/// about the steady state of `[flow]`, solved in the frequency domain (docs/design.md section 5.1).
/// It excludes `[motion]` and `[dynamics]`: it linearises about the steady flow.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrequencyResponseConfig {
    /// Reduced frequencies `k = omega c / (2 V)` (required, at least one, none twice), each in
    /// `[0.001, 10]` as `motion.k`. They are solved in increasing order, each from the
    /// solution of the one before.
    pub k: Vec<f64>,
    /// The BDF2 symbol of `steps_per_period` steps per period instead of the exact time
    /// derivative, `time_discrete = { steps_per_period = N }`, `N >= 4`: the response is then
    /// the small-amplitude limit of the time-domain solver's periodic state at that step.
    /// Default: none (exact).
    #[serde(default)]
    pub time_discrete: Option<TimeDiscrete>,
    /// Defect of each linear solve relative to its forcing at which it stops; default 1e-8,
    /// in `(0, 1)`.
    #[serde(default = "default_frequency_tolerance")]
    pub tolerance: f64,
    /// Krylov vectors per GMRES cycle; default 30, 1 to 500.
    #[serde(default = "default_frequency_krylov")]
    pub krylov_dimension: usize,
    /// Also solve the five steady Taylor tangents of the time-domain method and report the
    /// Taylor model's prediction beside the frequency response; default `true`.
    #[serde(default = "default_true")]
    pub taylor: bool,
    /// The lift whose point vortex the far field carries at `k > 0`: `"current"` (default,
    /// as the time-domain solver) or `"steady"`, held at the steady state's (docs/design.md,
    /// far-field vortex correction; measured in docs/results.md section 1.12).
    #[serde(default)]
    pub far_field_lift: FarFieldLift,
    /// Forced pitch or plunge runs of the time-domain solver whose first harmonics are marked
    /// in `frequency_response.png` and listed in `summary.json`: each its output folder or its
    /// `summary.json`, a relative path resolved against the scenario file's folder. Default:
    /// none.
    #[serde(default)]
    pub time_domain: Vec<std::path::PathBuf>,
    /// Further angles of attack, degrees, at which the steady flow is converged too: the
    /// steady curve `C(alpha)` the lag model built from the run carries beside its linear
    /// dynamics (docs/rom.md, the static nonlinearity). Each finite, `|alpha| < 30`, none
    /// equal to `flow.alpha_deg`; at least two when given. Default: none.
    #[serde(default)]
    pub static_alpha_deg: Vec<f64>,
}

/// `[frequency_response] far_field_lift`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FarFieldLift {
    /// The vortex of the current lift, as in steady flow.
    #[default]
    Current,
    /// The vortex of the steady state's lift, held through the motion.
    Steady,
}

/// `[frequency_response] time_discrete`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeDiscrete {
    /// Time steps per period of the motion, `>= 4`.
    pub steps_per_period: usize,
}

fn default_frequency_tolerance() -> f64 {
    crate::sensitivity::FrequencySettings::default().tolerance
}

fn default_frequency_krylov() -> usize {
    crate::sensitivity::FrequencySettings::default().krylov_dimension
}

fn default_true() -> bool {
    true
}

impl FrequencyResponseConfig {
    /// The solver settings of the table.
    pub fn settings(&self) -> crate::sensitivity::FrequencySettings {
        crate::sensitivity::FrequencySettings {
            tolerance: self.tolerance,
            krylov_dimension: self.krylov_dimension,
            ..Default::default()
        }
    }

    /// The time symbol of the table.
    pub fn symbol(&self) -> crate::sensitivity::TimeSymbol {
        match self.time_discrete {
            None => crate::sensitivity::TimeSymbol::Continuous,
            Some(t) => crate::sensitivity::TimeSymbol::Bdf2 {
                steps_per_period: t.steps_per_period,
            },
        }
    }
}
