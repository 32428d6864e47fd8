//! `aerosens export-jsbsim --database` checked with the real JSBSim (the `jsbsim` Python
//! package): a 3 Mach x 3 alpha database on the coarse grid is exported as 2-D tables, and
//! the coefficients JSBSim computes equal `database.csv` at the grid points and its bilinear
//! interpolation between them, rate terms included. A point marked as not converged is left
//! out of the tables (its alpha row) and named, never tabulated.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

mod common;
use common::python::run_client;
use common::sweep::{THREE_BY_THREE, coarse_sweep};
use common::{aerosens, assert_success};

const CHORD_FT: &str = "5";
const SPAN_FT: &str = "20";
const MACHS: [f64; 3] = [0.3, 0.45, 0.6];
const ALPHAS: [f64; 3] = [0.0, 2.0, 4.0];

fn build_database(dir: &Path) -> PathBuf {
    let sweep = coarse_sweep(
        dir,
        "sweep.toml",
        "jsbsim_small",
        "k = [0.05, 0.1]",
        THREE_BY_THREE,
    );
    let out = dir.join("db");
    assert_success(&aerosens(&[
        "database",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    out
}

fn export(db: &Path, xml: &Path, k: &str) -> std::process::Output {
    aerosens(&[
        "export-jsbsim",
        "--database",
        db.to_str().unwrap(),
        "--k",
        k,
        "--out",
        xml.to_str().unwrap(),
        "--chord-ft",
        CHORD_FT,
        "--span-ft",
        SPAN_FT,
    ])
}

/// `database.csv` values by column name, keyed by (mach, alpha_deg) as text.
fn csv_values(db: &Path) -> HashMap<(String, String), HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(db.join("database.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            let row: HashMap<String, String> = header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect();
            ((row["mach"].clone(), row["alpha_deg"].clone()), row)
        })
        .collect()
}

/// Bilinear interpolation of column `name` at (mach, alpha in rad), held at the edges.
fn bilinear(
    table: &HashMap<(String, String), HashMap<String, String>>,
    name: &str,
    mach: f64,
    alpha_rad: f64,
) -> f64 {
    let get = |m: f64, a: f64| -> f64 {
        table[&(m.to_string(), a.to_string())][name]
            .parse()
            .unwrap()
    };
    let bracket = |xs: &[f64], x: f64| {
        let i = (0..xs.len() - 1)
            .find(|&i| x <= xs[i + 1])
            .unwrap_or(xs.len() - 2);
        let t = ((x - xs[i]) / (xs[i + 1] - xs[i])).clamp(0.0, 1.0);
        (i, t)
    };
    let alphas_rad: Vec<f64> = ALPHAS.iter().map(|a: &f64| a.to_radians()).collect();
    let (i, s) = bracket(&alphas_rad, alpha_rad);
    let (j, t) = bracket(&MACHS, mach);
    let (a0, a1, m0, m1) = (ALPHAS[i], ALPHAS[i + 1], MACHS[j], MACHS[j + 1]);
    (1.0 - s) * ((1.0 - t) * get(m0, a0) + t * get(m1, a0))
        + s * ((1.0 - t) * get(m0, a1) + t * get(m1, a1))
}

fn fly(xml: &Path, cases: &str) -> Vec<serde_json::Value> {
    let stdout = run_client(
        "jsbsim_tables_check.py",
        &[xml.to_str().unwrap(), CHORD_FT, SPAN_FT, cases],
    );
    stdout
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn jsbsim_tables_equal_the_database_and_interpolate_between() {
    let dir = tempfile::tempdir().unwrap();
    let db = build_database(dir.path());
    let xml = dir.path().join("aero.xml");
    assert_success(&export(&db, &xml, "0.1"));
    let text = std::fs::read_to_string(&xml).unwrap();
    assert!(
        text.contains("Left out: nothing (every point converged)"),
        "{text}"
    );
    assert!(text.contains("<independentVar lookup=\"column\">velocities/mach</independentVar>"));

    let table = csv_values(&db);
    // Grid points (two with a pitch rate) and points between them.
    let cases = "[[0.3, 0.0, 0.0], [0.45, 2.0, 0.6], [0.6, 4.0, -0.4], [0.375, 1.0, 0.3], \
                 [0.52, 3.3, 0.0]]";
    let states = fly(&xml, cases);
    assert_eq!(states.len(), 5);
    let mut worst = 0.0f64;
    for (n, state) in states.iter().enumerate() {
        let get = |key: &str| state[key].as_f64().unwrap();
        let (mach, alpha) = (get("velocities/mach"), get("aero/alpha-rad"));
        let ci2vel = get("aero/ci2vel");
        let q_hat = get("velocities/q-aero-rad_sec") * ci2vel;
        let alphadot_hat = get("aero/alphadot-rad_sec") * ci2vel;
        for (name, column) in [("CL", "cl"), ("CD", "cd"), ("Cm", "cm")] {
            let basic = bilinear(&table, column, mach, alpha);
            let q = bilinear(&table, &format!("k0.1_{column}_q"), mach, alpha);
            let alphadot = bilinear(&table, &format!("k0.1_{column}_alphadot"), mach, alpha);
            let total = basic + q * q_hat + alphadot * alphadot_hat;
            for (term, expected) in [
                ("basic", basic),
                ("q", q),
                ("alphadot", alphadot),
                ("total", total),
            ] {
                let jsbsim = get(&format!("aero/coefficient/{name}_{term}"));
                let scale = expected.abs().max(1e-6);
                let relative = (jsbsim - expected).abs() / scale;
                worst = worst.max(relative);
                assert!(
                    relative < 1e-9,
                    "case {n} {name}_{term}: JSBSim {jsbsim}, database {expected}"
                );
            }
        }
        if n < 3 {
            // At a grid point the table value is the CSV value itself.
            let (m, a) = (MACHS[n].to_string(), ALPHAS[n].to_string());
            let cl: f64 = table[&(m, a)]["cl"].parse().unwrap();
            let jsbsim = get("aero/coefficient/CL_basic");
            assert!(
                (jsbsim - cl).abs() <= 1e-9 * cl.abs().max(1e-6),
                "{jsbsim} {cl}"
            );
        }
    }
    assert!(
        states
            .iter()
            .any(|s| s["velocities/q-aero-rad_sec"].as_f64().unwrap().abs() > 0.1)
    );
    println!("JSBSim tables against database.csv: worst relative difference {worst:.2e}");

    // A point that did not converge is flagged in the CSV and left out of the tables.
    let summary = db.join("points/0005/summary.json");
    let mut point: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    point["converged"] = serde_json::Value::Bool(false);
    point["derivatives"] = serde_json::Value::Null;
    std::fs::write(&summary, point.to_string()).unwrap();
    let collected = aerosens(&["database", "collect", db.to_str().unwrap()]);
    assert_success(&collected);
    let report = String::from_utf8_lossy(&collected.stdout);
    assert!(
        report.contains("point 0005 (M = 0.45, alpha = 4 deg): not converged"),
        "{report}"
    );
    let flagged = csv_values(&db);
    let row = &flagged[&("0.45".to_owned(), "4".to_owned())];
    assert_eq!(row["status"], "not_converged");
    assert_eq!(row["k0.1_cl_q"], "");
    assert_success(&export(&db, &xml, "0.1"));
    let text = std::fs::read_to_string(&xml).unwrap();
    assert!(
        text.contains("Left out: the row alpha = 4 deg (not converged at M = 0.45)"),
        "{text}"
    );
    let rows = text.matches("<tableData>").count();
    assert_eq!(rows, 9, "nine tables");
    assert!(
        !text.contains(&format!(" {} ", 4f64.to_radians())),
        "no alpha = 4 deg row"
    );
}

#[test]
fn export_of_a_folder_that_is_not_a_database_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("db");
    std::fs::create_dir_all(&db).unwrap();
    let output = export(&db, &dir.path().join("aero.xml"), "0.2");
    common::assert_bad_input(&output, &["database.json"]);
}
