//! Sweep files and database tables for the database tests.

use std::path::{Path, PathBuf};

/// Writes the sweep file `dir/file` over the steady NACA 0012 scenario on the 48 x 16 grid
/// (far field 20 chords, no VTK, no Taylor series): `[sweep]` with `name` and `sweep_keys`
/// (TOML lines such as `k = [0.1]`), the grid's `[set]` table, then `rest` (the `[[axis]]`
/// tables and anything after them).
pub fn coarse_sweep(dir: &Path, file: &str, name: &str, sweep_keys: &str, rest: &str) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/naca0012_steady.toml");
    let text = format!(
        r#"[sweep]
name = "{name}"
base = "{}"
{sweep_keys}

[set]
"grid.ni" = 48
"grid.nj" = 16
"grid.far_field_radius" = 20
"output.vtk" = false
"frequency_response.taylor" = false

{rest}"#,
        base.display()
    );
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

/// The 3 Mach x 3 alpha axes of the JSBSim and Slurm tests.
pub const THREE_BY_THREE: &str = r#"[[axis]]
key = "flow.mach"
values = [0.3, 0.45, 0.6]

[[axis]]
key = "flow.alpha_deg"
values = [0, 2, 4]
"#;

/// `database.csv` of the database in `dir` as header and rows of text, without the
/// wall-clock columns (`*_seconds`), the only ones two runs of a sweep may differ in.
pub fn table_without_timings(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(dir.join("database.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !header[i].ends_with("_seconds"))
        .collect();
    let rows = reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            keep.iter().map(|&i| r[i].to_owned()).collect()
        })
        .collect();
    (keep.iter().map(|&i| header[i].clone()).collect(), rows)
}
