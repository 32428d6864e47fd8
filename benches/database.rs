//! Database benchmark: points per hour of the local executor on the coarse 64 x 24 grid with
//! one worker, with two workers (points in parallel, one solver thread each) and with one
//! worker on two solver threads (threads inside each point); then the time per point against
//! the grid size. Ratios are between lines of the same run.
//!
//! Run with `cargo bench --bench database`.

use std::path::Path;
use std::time::Instant;

use aerosens::database::{LocalOptions, Plan, Sweep, run_local};

/// A sweep of 4 Mach x 2 alpha (continuation off: eight independent points) on an `ni x nj`
/// grid, `threads` solver threads per point.
fn sweep(ni: usize, nj: usize, threads: usize, machs: &str, alphas: &str) -> Sweep {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/naca0012_steady.toml");
    let text = format!(
        r#"[sweep]
name = "bench"
base = "{}"
k = [0.1]
continuation = "none"
threads_per_point = {threads}
[set]
"grid.ni" = {ni}
"grid.nj" = {nj}
"grid.far_field_radius" = 20
"output.vtk" = false
"frequency_response.taylor" = false
[[axis]]
key = "flow.mach"
values = [{machs}]
[[axis]]
key = "flow.alpha_deg"
values = [{alphas}]
"#,
        base.display()
    );
    Sweep::from_toml_str(&text, "bench sweep", Path::new(".")).expect("the bench sweep is valid")
}

/// Runs `sweep` into a fresh folder with `workers`; returns wall seconds and points.
fn time(sweep: &Sweep, workers: usize) -> (f64, usize) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let plan = Plan::new(sweep).expect("a plan");
    plan.create_or_resume(dir.path())
        .expect("the database folder");
    let start = Instant::now();
    let report = run_local(
        dir.path(),
        &plan,
        LocalOptions {
            workers,
            progress: false,
        },
    )
    .expect("the sweep runs");
    (start.elapsed().as_secs_f64(), report.run)
}

fn main() {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("database benchmark, {cores} cores");
    let machs = "0.3, 0.4, 0.5, 0.6";
    let alphas = "0, 2";
    let mut base_rate = None;
    for (label, threads, workers) in [
        ("1 worker, 1 thread per point", 1, 1),
        ("2 workers, 1 thread per point (points in parallel)", 1, 2),
        ("1 worker, 2 threads per point (threads inside)", 2, 1),
    ] {
        let (seconds, points) = time(&sweep(64, 24, threads, machs, alphas), workers);
        let per_hour = points as f64 / seconds * 3600.0;
        let ratio = *base_rate.get_or_insert(per_hour);
        println!(
            "  {label:<52} {points} points in {seconds:6.1} s: {per_hour:7.0} points/h \
             ({:.2} x one worker)",
            per_hour / ratio
        );
    }
    println!("time per point against grid size (1 worker, 1 thread, M = 0.5, alpha = 2 deg):");
    let mut reference = None;
    for (ni, nj) in [(32, 12), (48, 16), (64, 24), (96, 32), (128, 40)] {
        let (seconds, _) = time(&sweep(ni, nj, 1, "0.5", "2"), 1);
        let cells = (ni * nj) as f64;
        let (s0, c0) = *reference.get_or_insert((seconds, cells));
        println!(
            "  {ni:>4} x {nj:<3} {:>6} cells: {seconds:6.2} s per point ({:5.2} x the time, \
             {:5.2} x the cells of 32 x 12)",
            ni * nj,
            seconds / s0,
            cells / c0
        );
    }
}
