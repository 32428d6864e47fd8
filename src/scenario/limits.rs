//! The allowed ranges of the keys, in tables the validation checks against: the counts
//! ([`COUNT_LIMITS`]; the scenario, the sweep file and the command line), the real numbers
//! with fixed bounds ([`REAL_LIMITS`]), and the ranges that depend on another key or a parity
//! ([`RULES`], whose sentences are the validation's messages). [`ranges_markdown`] writes them
//! as the table of docs/guide.md section 10, which a test keeps current.

/// The allowed range of one count, `min ..= max`, with the reason for its upper bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CountLimit {
    /// The key as written: a dotted scenario key, a sweep key or a command-line flag.
    pub key: &'static str,
    /// What is counted, in the field's words.
    pub what: &'static str,
    /// Smallest value allowed.
    pub min: usize,
    /// Largest value allowed.
    pub max: usize,
    /// Why the upper bound lies there.
    pub why: &'static str,
}

impl CountLimit {
    /// Whether `value` lies in `min ..= max`.
    pub fn contains(&self, value: usize) -> bool {
        (self.min..=self.max).contains(&value)
    }

    /// What is allowed, in one phrase: the range and why.
    pub fn allowed(&self) -> String {
        format!(
            "the number of {} must be from {} to {}: {}",
            self.what, self.min, self.max, self.why
        )
    }
}

// GMRES keeps every vector of a cycle: a basis of 500 on the default 300 x 100 grid holds
// 0.5 GB per right-hand side, and past a few hundred vectors a restart costs less than the
// orthogonalisation against the basis.
const KRYLOV_WHY: &str = "each vector is a copy of the flow state, and past a few hundred \
                          vectors a restart is cheaper";

/// Most Krylov vectors of one GMRES cycle, in every solver.
const MAX_KRYLOV_DIMENSION: usize = 500;

// The 1024 threads of the largest nodes in use; more only add contention, and each thread
// spawned costs a stack.
const MAX_THREADS: usize = 1024;

/// `solver.krylov_dimension` (0: LU-SGS sweeps alone).
pub const SOLVER_KRYLOV_DIMENSION: CountLimit = CountLimit {
    key: "solver.krylov_dimension",
    what: "Krylov vectors of each Newton-GMRES step",
    min: 0,
    max: MAX_KRYLOV_DIMENSION,
    why: KRYLOV_WHY,
};

/// `solver.max_iterations`: the run keeps a report of every iteration, and a steady solve
/// that has not converged in a million iterations does not converge.
pub const SOLVER_MAX_ITERATIONS: CountLimit = CountLimit {
    key: "solver.max_iterations",
    what: "steady iterations",
    min: 1,
    max: 1_000_000,
    why: "the run keeps a report of every iteration, and a steady solve converges in far fewer",
};

/// `solver.threads` (0: all cores).
pub const SOLVER_THREADS: CountLimit = CountLimit {
    key: "solver.threads",
    what: "worker threads (0: all cores)",
    min: 0,
    max: MAX_THREADS,
    why: "more threads than the largest node has cores only add contention",
};

/// `solver.stall_iterations` (0: never stalled).
pub const SOLVER_STALL_ITERATIONS: CountLimit = CountLimit {
    key: "solver.stall_iterations",
    what: "iterations without progress that stop a steady solve (0: never)",
    min: 0,
    max: SOLVER_MAX_ITERATIONS.max,
    why: "more than solver.max_iterations can take are never reached",
};

/// `solver.first_order_iterations`.
pub const SOLVER_FIRST_ORDER_ITERATIONS: CountLimit = CountLimit {
    key: "solver.first_order_iterations",
    what: "first-order iterations before the configured reconstruction",
    min: 0,
    max: SOLVER_MAX_ITERATIONS.max,
    why: "more than solver.max_iterations can take are never reached",
};

/// `time.checkpoint_every` (0: no checkpoints).
pub const TIME_CHECKPOINT_EVERY: CountLimit = CountLimit {
    key: "time.checkpoint_every",
    what: "time steps between checkpoints (0: none)",
    min: 0,
    max: 1_000_000,
    why: "a run takes at most 1e6 time steps",
};

/// `time.vtk_every` (0: no snapshots).
pub const TIME_VTK_EVERY: CountLimit = CountLimit {
    key: "time.vtk_every",
    what: "time steps between flow-field snapshots (0: none)",
    min: 0,
    max: 1_000_000,
    why: "a run takes at most 1e6 time steps",
};

/// `dynamics.sub_iterations` (0: one predictor-corrector pass).
pub const DYNAMICS_SUB_ITERATIONS: CountLimit = CountLimit {
    key: "dynamics.sub_iterations",
    what: "repeated flow steps per time step",
    min: 0,
    max: 100,
    why: "each is a whole flow step, and a coupling that has not converged in a hundred does \
          not converge",
};

/// `solver.coarse_levels` (0: the sweep alone).
pub const SOLVER_COARSE_LEVELS: CountLimit = CountLimit {
    key: "solver.coarse_levels",
    what: "coarse levels of the preconditioner's V-cycle (0: the sweep alone)",
    min: 0,
    max: 16,
    why: "each level halves the cells each way, so no grid has more levels than that, and \
          the V-cycle stops at the coarsest the grid has",
};

/// `time.inner_iterations`: the pseudo-time iterations of one physical time step.
pub const TIME_INNER_ITERATIONS: CountLimit = CountLimit {
    key: "time.inner_iterations",
    what: "inner iterations per time step",
    min: 1,
    max: 1000,
    why: "a time step that has not converged in a thousand inner iterations does not \
          converge; the default is 30",
};

/// `sensitivities.krylov_dimension`.
pub const SENSITIVITIES_KRYLOV_DIMENSION: CountLimit = CountLimit {
    key: "sensitivities.krylov_dimension",
    what: "Krylov vectors per GMRES cycle",
    min: 1,
    max: MAX_KRYLOV_DIMENSION,
    why: KRYLOV_WHY,
};

/// `sensitivities.max_cycles`: 1000 cycles of 60 vectors are 60000 iterations, a hundred
/// times what a tangent solve that converges takes.
pub const SENSITIVITIES_MAX_CYCLES: CountLimit = CountLimit {
    key: "sensitivities.max_cycles",
    what: "GMRES cycles",
    min: 1,
    max: 1000,
    why: "a tangent solve that converges takes far fewer",
};

/// `frequency_response.krylov_dimension`.
pub const FREQUENCY_KRYLOV_DIMENSION: CountLimit = CountLimit {
    key: "frequency_response.krylov_dimension",
    what: "Krylov vectors per GMRES cycle",
    min: 1,
    max: MAX_KRYLOV_DIMENSION,
    why: KRYLOV_WHY,
};

/// `sweep.threads_per_point` of a sweep file: a point's `solver.threads`.
pub const SWEEP_THREADS_PER_POINT: CountLimit = CountLimit {
    key: "sweep.threads_per_point",
    what: "solver threads of one point",
    min: 1,
    max: MAX_THREADS,
    why: SOLVER_THREADS.why,
};

/// Most points one sweep may have.
pub const MAX_SWEEP_POINTS: usize = 100_000;

/// `slurm.lines_per_task` of a sweep file.
pub const SLURM_LINES_PER_TASK: CountLimit = CountLimit {
    key: "slurm.lines_per_task",
    what: "lines (or points) of one array task",
    min: 1,
    max: MAX_SWEEP_POINTS,
    why: "a sweep has at most 100000 points",
};

/// `slurm.max_running` of a sweep file: the `%N` of `--array`.
pub const SLURM_MAX_RUNNING: CountLimit = CountLimit {
    key: "slurm.max_running",
    what: "array tasks running at once",
    min: 1,
    max: MAX_SWEEP_POINTS,
    why: "a sweep has at most 100000 points, so no more tasks than that can run",
};

/// `aerosens database --workers`: lines run at once by the local executor.
pub const DATABASE_WORKERS: CountLimit = CountLimit {
    key: "--workers",
    what: "lines run at once",
    min: 1,
    max: MAX_THREADS,
    why: "each line runs on its own thread, and more than the largest node has cores only add \
          contention",
};

/// Every limit, for the documentation.
pub const COUNT_LIMITS: [CountLimit; 17] = [
    SOLVER_KRYLOV_DIMENSION,
    SOLVER_MAX_ITERATIONS,
    SOLVER_THREADS,
    SOLVER_COARSE_LEVELS,
    SOLVER_STALL_ITERATIONS,
    SOLVER_FIRST_ORDER_ITERATIONS,
    TIME_INNER_ITERATIONS,
    TIME_CHECKPOINT_EVERY,
    TIME_VTK_EVERY,
    DYNAMICS_SUB_ITERATIONS,
    SENSITIVITIES_KRYLOV_DIMENSION,
    SENSITIVITIES_MAX_CYCLES,
    FREQUENCY_KRYLOV_DIMENSION,
    SWEEP_THREADS_PER_POINT,
    SLURM_LINES_PER_TASK,
    SLURM_MAX_RUNNING,
    DATABASE_WORKERS,
];

/// One end of a real range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// The value itself is allowed.
    Closed(f64),
    /// The value itself is not.
    Open(f64),
    /// No bound on this side.
    Unbounded,
}

/// The allowed range of a real number with fixed bounds; it must also be finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealLimit {
    /// The dotted scenario key.
    pub key: &'static str,
    /// Lower end.
    pub low: End,
    /// Upper end.
    pub high: End,
    /// What is allowed, in the field's words: the validation's message, which states the
    /// range as [`RealLimit::interval`] writes it.
    pub allowed: &'static str,
}

impl RealLimit {
    /// Whether `value` is finite and within the ends.
    pub fn contains(&self, value: f64) -> bool {
        let above = match self.low {
            End::Closed(a) => value >= a,
            End::Open(a) => value > a,
            End::Unbounded => true,
        };
        let below = match self.high {
            End::Closed(b) => value <= b,
            End::Open(b) => value < b,
            End::Unbounded => true,
        };
        value.is_finite() && above && below
    }

    /// The range in interval notation: `[0.1, 1)`, `(-30, 30)`, `> 0`, `>= 1`.
    pub fn interval(&self) -> String {
        let number = crate::output::toml_float;
        let end = |e: End, closed: char, open: char| match e {
            End::Closed(x) => Some((closed, x)),
            End::Open(x) => Some((open, x)),
            End::Unbounded => None,
        };
        match (end(self.low, '[', '('), end(self.high, ']', ')')) {
            (Some((l, a)), Some((h, b))) => format!("{l}{}, {}{h}", number(a), number(b)),
            (Some((l, a)), None) => format!("{} {}", if l == '[' { ">=" } else { ">" }, number(a)),
            (None, Some((h, b))) => format!("{} {}", if h == ']' { "<=" } else { "<" }, number(b)),
            (None, None) => "any finite number".to_owned(),
        }
    }
}

const ANGLE: &str = "the angle of attack must lie in (-30, 30) degrees";
const ANGLE_RANGE: (End, End) = (End::Open(-30.0), End::Open(30.0));
const POSITIVE: End = End::Open(0.0);

/// `flow.mach`: the Mach floor of [`crate::kinematics::MIN_MACH`].
pub const FLOW_MACH: RealLimit = RealLimit {
    key: "flow.mach",
    low: End::Closed(crate::kinematics::MIN_MACH),
    high: End::Open(1.0),
    allowed: "the Mach number must lie in [0.1, 1): the scheme has no low-Mach \
              preconditioning, and below M = 0.1 its numerical dissipation swamps the flow",
};

/// `flow.alpha_deg`.
pub const FLOW_ALPHA_DEG: RealLimit = RealLimit {
    key: "flow.alpha_deg",
    low: ANGLE_RANGE.0,
    high: ANGLE_RANGE.1,
    allowed: ANGLE,
};

/// `flow.gamma`.
pub const FLOW_GAMMA: RealLimit = RealLimit {
    key: "flow.gamma",
    low: End::Open(1.0),
    high: End::Unbounded,
    allowed: "the ratio of specific heats must be > 1",
};

/// `grid.far_field_radius`, of both generated families.
pub const GRID_FAR_FIELD_RADIUS: RealLimit = RealLimit {
    key: "grid.far_field_radius",
    low: End::Closed(2.0),
    high: End::Unbounded,
    allowed: "the far-field radius must be >= 2 chords so that the far field lies outside the \
              body",
};

/// `grid.wall_spacing`.
pub const GRID_WALL_SPACING: RealLimit = RealLimit {
    key: "grid.wall_spacing",
    low: POSITIVE,
    high: End::Unbounded,
    allowed: "a grid spacing must be > 0 (chords)",
};

/// `grid.leading_edge_spacing`.
pub const GRID_LEADING_EDGE_SPACING: RealLimit = RealLimit {
    key: "grid.leading_edge_spacing",
    ..GRID_WALL_SPACING
};

/// `grid.trailing_edge_spacing`.
pub const GRID_TRAILING_EDGE_SPACING: RealLimit = RealLimit {
    key: "grid.trailing_edge_spacing",
    ..GRID_WALL_SPACING
};

/// `solver.limiter_threshold`.
pub const SOLVER_LIMITER_THRESHOLD: RealLimit = RealLimit {
    key: "solver.limiter_threshold",
    low: End::Closed(0.0),
    high: End::Unbounded,
    allowed: "the limiter threshold constant K must be >= 0",
};

/// `solver.cfl`.
pub const SOLVER_CFL: RealLimit = RealLimit {
    key: "solver.cfl",
    low: POSITIVE,
    high: End::Unbounded,
    allowed: "the CFL number must be > 0",
};

/// `solver.cfl_growth`.
pub const SOLVER_CFL_GROWTH: RealLimit = RealLimit {
    key: "solver.cfl_growth",
    low: End::Closed(1.0),
    high: End::Unbounded,
    allowed: "the CFL growth factor per iteration must be >= 1",
};

/// `solver.residual_drop_orders`.
pub const SOLVER_RESIDUAL_DROP_ORDERS: RealLimit = RealLimit {
    key: "solver.residual_drop_orders",
    low: POSITIVE,
    high: End::Unbounded,
    allowed: "the residual drop must be > 0 orders of magnitude",
};

/// `sensitivities.tolerance`.
pub const SENSITIVITIES_TOLERANCE: RealLimit = RealLimit {
    key: "sensitivities.tolerance",
    low: POSITIVE,
    high: End::Open(1.0),
    allowed: "the relative tolerance of the tangent solve must lie in (0, 1)",
};

/// `sensitivities.steady_tolerance`.
pub const SENSITIVITIES_STEADY_TOLERANCE: RealLimit = RealLimit {
    key: "sensitivities.steady_tolerance",
    low: POSITIVE,
    high: End::Open(1.0),
    allowed: "the relative tolerance of the steady tangent solve must lie in (0, 1)",
};

/// `frequency_response.k`, each of them.
pub const FREQUENCY_RESPONSE_K: RealLimit = RealLimit {
    key: "frequency_response.k",
    low: End::Closed(crate::kinematics::MIN_REDUCED_FREQUENCY),
    high: End::Closed(crate::kinematics::MAX_REDUCED_FREQUENCY),
    allowed: "each reduced frequency k = omega c / (2 V) must lie in [0.001, 10], as motion.k: \
              below, a period lasts over 6000 chords of travel",
};

/// `frequency_response.tolerance`.
pub const FREQUENCY_RESPONSE_TOLERANCE: RealLimit = RealLimit {
    key: "frequency_response.tolerance",
    low: POSITIVE,
    high: End::Open(1.0),
    allowed: "the relative tolerance of the linear solves must lie in (0, 1)",
};

/// `motion.alpha0_deg` of a pitch or plunge.
pub const MOTION_ALPHA0_DEG: RealLimit = RealLimit {
    key: "motion.alpha0_deg",
    low: ANGLE_RANGE.0,
    high: ANGLE_RANGE.1,
    allowed: "the mean angle of attack must lie in (-30, 30) degrees",
};

/// `motion.k` of a pitch or plunge.
pub const MOTION_K: RealLimit = RealLimit {
    key: "motion.k",
    low: End::Closed(crate::kinematics::MIN_REDUCED_FREQUENCY),
    high: End::Closed(crate::kinematics::MAX_REDUCED_FREQUENCY),
    allowed: "the reduced frequency k = omega c / (2 V) must lie in [0.001, 10]: below, a \
              period lasts over 6000 chords of travel; above, a period is shorter than the \
              time sound takes to cross a tenth of the chord",
};

/// `motion.alpha_start_deg` of a ramp.
pub const MOTION_ALPHA_START_DEG: RealLimit = RealLimit {
    key: "motion.alpha_start_deg",
    low: ANGLE_RANGE.0,
    high: ANGLE_RANGE.1,
    allowed: ANGLE,
};

/// `motion.alpha_end_deg` of a ramp.
pub const MOTION_ALPHA_END_DEG: RealLimit = RealLimit {
    key: "motion.alpha_end_deg",
    ..MOTION_ALPHA_START_DEG
};

/// `motion.duration` of a ramp.
pub const MOTION_DURATION: RealLimit = RealLimit {
    key: "motion.duration",
    low: POSITIVE,
    high: End::Unbounded,
    allowed: "the ramp duration must be > 0 (time units c / a_inf)",
};

/// `time.dt`.
pub const TIME_DT: RealLimit = RealLimit {
    key: "time.dt",
    low: POSITIVE,
    high: End::Unbounded,
    allowed: "the time step must be > 0 (time units c / a_inf)",
};

/// `time.inner_drop_orders`.
pub const TIME_INNER_DROP_ORDERS: RealLimit = RealLimit {
    key: "time.inner_drop_orders",
    low: POSITIVE,
    high: End::Unbounded,
    allowed: "the inner residual drop must be > 0 orders of magnitude",
};

/// `dynamics.release_pitch_deg`.
pub const DYNAMICS_RELEASE_PITCH_DEG: RealLimit = RealLimit {
    key: "dynamics.release_pitch_deg",
    low: ANGLE_RANGE.0,
    high: ANGLE_RANGE.1,
    allowed: "the release angle above the spring's rest angle must lie in (-30, 30) degrees",
};

/// `dynamics.release_plunge`.
pub const DYNAMICS_RELEASE_PLUNGE: RealLimit = RealLimit {
    key: "dynamics.release_plunge",
    low: End::Closed(-1.0),
    high: End::Closed(1.0),
    allowed: "the release plunge must lie in [-1, 1] chords",
};

/// `dynamics.sub_iteration_tolerance`.
pub const DYNAMICS_SUB_ITERATION_TOLERANCE: RealLimit = RealLimit {
    key: "dynamics.sub_iteration_tolerance",
    low: POSITIVE,
    high: End::Unbounded,
    allowed: "the sub-iteration tolerance (radians, chords) must be > 0",
};

/// Every real range with fixed bounds, for the documentation.
pub const REAL_LIMITS: [RealLimit; 25] = [
    FLOW_MACH,
    FLOW_ALPHA_DEG,
    FLOW_GAMMA,
    GRID_FAR_FIELD_RADIUS,
    GRID_WALL_SPACING,
    GRID_LEADING_EDGE_SPACING,
    GRID_TRAILING_EDGE_SPACING,
    SOLVER_LIMITER_THRESHOLD,
    SOLVER_CFL,
    SOLVER_CFL_GROWTH,
    SOLVER_RESIDUAL_DROP_ORDERS,
    SENSITIVITIES_TOLERANCE,
    SENSITIVITIES_STEADY_TOLERANCE,
    FREQUENCY_RESPONSE_K,
    FREQUENCY_RESPONSE_TOLERANCE,
    MOTION_ALPHA0_DEG,
    MOTION_K,
    MOTION_ALPHA_START_DEG,
    MOTION_ALPHA_END_DEG,
    MOTION_DURATION,
    TIME_DT,
    TIME_INNER_DROP_ORDERS,
    DYNAMICS_RELEASE_PITCH_DEG,
    DYNAMICS_RELEASE_PLUNGE,
    DYNAMICS_SUB_ITERATION_TOLERANCE,
];

/// A range that depends on another key or a parity: the key and what is allowed, the
/// sentence the validation's message opens with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rule {
    /// The dotted scenario key.
    pub key: &'static str,
    /// What is allowed.
    pub allowed: &'static str,
}

/// `case.name`.
pub const CASE_NAME: Rule = Rule {
    key: "case.name",
    allowed: "the case name names the output folder: it must be a non-empty file name without \
              path separators",
};

/// `geometry.pivot`.
pub const GEOMETRY_PIVOT: Rule = Rule {
    key: "geometry.pivot",
    allowed: "the pivot coordinates (chords) must be finite numbers",
};

/// `grid.ni`.
pub const GRID_NI: Rule = Rule {
    key: "grid.ni",
    allowed: "the number of cells around the airfoil must be even and from 16 to 100000",
};

/// `grid.nj`.
pub const GRID_NJ: Rule = Rule {
    key: "grid.nj",
    allowed: "the number of cells from the wall to the far field must be from 2 to 100000",
};

/// `grid.n` of the square family.
pub const GRID_N: Rule = Rule {
    key: "grid.n",
    allowed: "the number of cells each way of the square grid must be even and from 16 to 2048",
};

/// `solver.cfl_max`.
pub const SOLVER_CFL_MAX: Rule = Rule {
    key: "solver.cfl_max",
    allowed: "the largest CFL number must be >= solver.cfl",
};

/// `motion.alpha1_deg` of a pitch or plunge.
pub const MOTION_ALPHA1_DEG: Rule = Rule {
    key: "motion.alpha1_deg",
    allowed: "the angle of attack alpha0 +- alpha1 must stay in (-30, 30) degrees",
};

/// `time.steps_per_period`.
pub const TIME_STEPS_PER_PERIOD: Rule = Rule {
    key: "time.steps_per_period",
    allowed: "the number of time steps per period must be >= 4",
};

/// `time.periods`.
pub const TIME_PERIODS: Rule = Rule {
    key: "time.periods",
    allowed: "the run must take from 1 to 1e6 time steps",
};

/// `time.duration`.
pub const TIME_DURATION: Rule = Rule {
    key: "time.duration",
    allowed: "the run's duration must be > 0 (time units c / a_inf) and take at most 1e6 time \
              steps",
};

/// `frequency_response.static_alpha_deg`.
pub const FREQUENCY_RESPONSE_STATIC_ALPHA_DEG: Rule = Rule {
    key: "frequency_response.static_alpha_deg",
    allowed: "each angle must satisfy |alpha| < 30 deg and differ from flow.alpha_deg",
};

/// `frequency_response.time_discrete.steps_per_period`.
pub const FREQUENCY_RESPONSE_STEPS_PER_PERIOD: Rule = Rule {
    key: "frequency_response.time_discrete.steps_per_period",
    allowed: "the BDF2 symbol needs at least 4 steps per period",
};

/// `dynamics.swap_to_rom_after_periods`.
pub const DYNAMICS_SWAP_TO_ROM_AFTER_PERIODS: Rule = Rule {
    key: "dynamics.swap_to_rom_after_periods",
    allowed: "the CFD window before the swap to the reduced-order model must lie in (0, \
              time.periods) periods",
};

/// Every range that depends on another key or a parity, for the documentation.
pub const RULES: [Rule; 13] = [
    CASE_NAME,
    GEOMETRY_PIVOT,
    GRID_NI,
    GRID_NJ,
    GRID_N,
    SOLVER_CFL_MAX,
    MOTION_ALPHA1_DEG,
    TIME_STEPS_PER_PERIOD,
    TIME_PERIODS,
    TIME_DURATION,
    FREQUENCY_RESPONSE_STATIC_ALPHA_DEG,
    FREQUENCY_RESPONSE_STEPS_PER_PERIOD,
    DYNAMICS_SWAP_TO_ROM_AFTER_PERIODS,
];

/// Every key's range as a Markdown table sorted by key: the table of docs/guide.md section 10.
pub fn ranges_markdown() -> String {
    let mut rows: Vec<(&str, String, String)> = Vec::new();
    for limit in COUNT_LIMITS {
        let range = format!("{} to {}", limit.min, limit.max);
        rows.push((limit.key, range, format!("{}: {}", limit.what, limit.why)));
    }
    for limit in REAL_LIMITS {
        rows.push((limit.key, limit.interval(), limit.allowed.to_owned()));
    }
    for rule in RULES {
        rows.push((rule.key, "see the rule".to_owned(), rule.allowed.to_owned()));
    }
    rows.sort_by(|a, b| a.0.cmp(b.0));
    let mut table = "| key | range | what is allowed |\n|---|---|---|\n".to_owned();
    for (key, range, allowed) in rows {
        // A bar in the text would end its cell.
        let allowed = allowed.replace('|', "\\|");
        table += &format!("| `{key}` | {range} | {allowed} |\n");
    }
    table
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each real range's message states the range the validation checks.
    #[test]
    fn every_real_limit_states_its_interval() {
        for limit in REAL_LIMITS {
            assert!(
                limit.allowed.contains(&limit.interval()),
                "{}: {} / {}",
                limit.key,
                limit.interval(),
                limit.allowed
            );
        }
        assert!(FLOW_MACH.contains(0.1) && !FLOW_MACH.contains(1.0));
        assert!(!FLOW_GAMMA.contains(f64::INFINITY) && !FLOW_GAMMA.contains(f64::NAN));
    }

    /// docs/guide.md section 10 is the table [`ranges_markdown`] writes, between its markers.
    #[test]
    fn the_guide_lists_every_keys_range() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/guide.md");
        let guide = std::fs::read_to_string(path).unwrap();
        let (begin, end) = (GUIDE_TABLE_BEGIN, GUIDE_TABLE_END);
        let start = guide
            .find(begin)
            .expect("the guide has the table's first marker");
        let stop = guide
            .find(end)
            .expect("the guide has the table's last marker");
        let written = guide[start + begin.len()..stop].trim();
        let table = ranges_markdown();
        assert!(
            written == table.trim(),
            "docs/guide.md section 10 is not the table of src/scenario/limits.rs; put this \
             between its markers:\n{table}"
        );
    }

    const GUIDE_TABLE_BEGIN: &str = "<!-- ranges: written by limits::ranges_markdown -->";
    const GUIDE_TABLE_END: &str = "<!-- end of ranges -->";

    #[test]
    fn every_limit_is_a_range_of_its_own_key() {
        for (n, limit) in COUNT_LIMITS.iter().enumerate() {
            assert!(limit.min <= limit.max, "{}", limit.key);
            assert!(
                COUNT_LIMITS[n + 1..].iter().all(|l| l.key != limit.key),
                "{} twice",
                limit.key
            );
        }
    }
}
