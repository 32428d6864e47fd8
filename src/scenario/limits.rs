//! The allowed ranges of the counts that size memory or threads, in one table: the scenario's
//! validation, the sweep file and the command line check against it, and the documentation of
//! the keys can be generated from [`COUNT_LIMITS`].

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
pub const COUNT_LIMITS: [CountLimit; 12] = [
    SOLVER_KRYLOV_DIMENSION,
    SOLVER_MAX_ITERATIONS,
    SOLVER_THREADS,
    SOLVER_COARSE_LEVELS,
    TIME_INNER_ITERATIONS,
    SENSITIVITIES_KRYLOV_DIMENSION,
    SENSITIVITIES_MAX_CYCLES,
    FREQUENCY_KRYLOV_DIMENSION,
    SWEEP_THREADS_PER_POINT,
    SLURM_LINES_PER_TASK,
    SLURM_MAX_RUNNING,
    DATABASE_WORKERS,
];

#[cfg(test)]
mod tests {
    use super::*;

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
