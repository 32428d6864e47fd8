//! The `<aerodynamics>` section of a JSBSim aircraft from a database: 2-D tables in
//! `aero/alpha-rad` (rows) and `velocities/mach` (columns), which JSBSim interpolates
//! bilinearly and holds constant beyond their edges.
//!
//! For each of CL, CD and Cm (`C` below) the section defines
//!
//! - `aero/coefficient/C_basic`: the steady coefficient;
//! - `aero/coefficient/C_q`: the pitch-rate derivative per `q c/(2V)`, and
//!   `aero/coefficient/C_alphadot` per `alpha_dot c/(2V)`, both separated in the frequency
//!   domain at one reduced frequency k of the database (docs/design.md section 5.1);
//! - `aero/coefficient/C_total = C_basic + C_q q^ + C_alphadot alpha_dot^` with
//!   `q^ = velocities/q-aero-rad_sec * aero/ci2vel`,
//!   `alpha_dot^ = aero/alphadot-rad_sec * aero/ci2vel`;
//!
//! and the axes LIFT, DRAG and PITCH as the model-file export does
//! ([`super::jsbsim`]). Only converged points are tabulated: a table is a full grid, so an
//! alpha row or a Mach column holding a point that did not converge is left out (the line
//! with the most such points first, rows before columns) and named in a comment.

use std::fmt::Write;

use super::jsbsim::{WingGeometry, number};
use crate::database::{Collection, Plan};
use crate::output::toml_float;
use crate::output::xml;

/// The coefficients tabulated, with their JSBSim names.
const COEFFICIENTS: [&str; 3] = ["CL", "CD", "Cm"];

/// The terms of each coefficient: its own table and its two rate derivatives.
const TERMS: [&str; 3] = ["basic", "q", "alphadot"];

/// The tables of a database at one reduced frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct DatabaseTables {
    /// Name of the database.
    pub name: String,
    /// The reduced frequency the rate derivatives are taken at.
    pub k: f64,
    /// Angles of attack of the rows, degrees, increasing.
    pub alphas_deg: Vec<f64>,
    /// Mach numbers of the columns, increasing.
    pub machs: Vec<f64>,
    /// `values[c][t][row][column]`: coefficient `c` of CL, CD, Cm, term `t` of the basic
    /// coefficient, its q and its alpha_dot derivative.
    pub values: [[Vec<Vec<f64>>; 3]; 3],
    /// One sentence per line left out, saying why.
    pub left_out: Vec<String>,
}

/// What a point contributes: `None` if it is not tabulated (not converged).
type Cell = Option<[[f64; 3]; 3]>;

impl DatabaseTables {
    /// The tables of the converged points of `collection` with the rate derivatives at `k`
    /// (the lowest k of the database without one). An error (bad input) says why there is no
    /// table: another axis than Mach and alpha, an unknown k, too few converged points.
    pub fn new(plan: &Plan, collection: &Collection, k: Option<f64>) -> Result<Self, String> {
        let k_index = match k {
            None => 0,
            Some(k) => plan
                .k
                .iter()
                .position(|&x| (x - k).abs() <= 1e-12 * k.abs())
                .ok_or_else(|| {
                    let ks: Vec<String> = plan.k.iter().map(|&k| toml_float(k)).collect();
                    format!(
                        "--k {}: the database has k = {}",
                        toml_float(k),
                        ks.join(", ")
                    )
                })?,
        };
        for (a, key) in plan.axis_keys.iter().enumerate() {
            let mut values: Vec<&String> = plan.points.iter().map(|p| &p.values[a]).collect();
            values.sort();
            values.dedup();
            if !["flow.mach", "flow.alpha_deg"].contains(&key.as_str()) && values.len() > 1 {
                return Err(format!(
                    "the database varies `{key}`: JSBSim tables are in alpha and Mach only; \
                     sweep it with a single value"
                ));
            }
        }
        let distinct = |f: fn(&crate::database::plan::PlannedPoint) -> f64| {
            let mut v: Vec<f64> = plan.points.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let mut alphas = distinct(|p| p.alpha_deg);
        let mut machs = distinct(|p| p.mach);
        let cell = |alpha: f64, mach: f64| -> Cell {
            let point = plan
                .points
                .iter()
                .find(|p| p.alpha_deg == alpha && p.mach == mach)?;
            let r = collection.results[point.index].as_ref()?;
            let d = r.derivatives.as_ref().filter(|_| r.converged)?;
            let s = &d.frequency[k_index].separated;
            Some([
                [r.cl?, s.cl_q, s.cl_alphadot],
                [r.cd?, s.cd_q, s.cd_alphadot],
                [r.cm?, s.cm_q, s.cm_alphadot],
            ])
        };
        let mut left_out = Vec::new();
        loop {
            let bad: Vec<(f64, f64)> = alphas
                .iter()
                .flat_map(|&a| machs.iter().map(move |&m| (a, m)))
                .filter(|&(a, m)| cell(a, m).is_none())
                .collect();
            if bad.is_empty() {
                break;
            }
            let in_row = |a: f64| bad.iter().filter(|b| b.0 == a).count();
            let in_column = |m: f64| bad.iter().filter(|b| b.1 == m).count();
            let row = alphas
                .iter()
                .copied()
                .max_by_key(|&a| in_row(a))
                .expect("rows");
            let column = machs
                .iter()
                .copied()
                .max_by_key(|&m| in_column(m))
                .expect("columns");
            let names = |list: Vec<f64>| {
                list.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            if in_row(row) >= in_column(column) {
                let at: Vec<f64> = bad.iter().filter(|b| b.0 == row).map(|b| b.1).collect();
                left_out.push(format!(
                    "the row alpha = {row} deg (not converged at M = {})",
                    names(at)
                ));
                alphas.retain(|&a| a != row);
            } else {
                let at: Vec<f64> = bad.iter().filter(|b| b.1 == column).map(|b| b.0).collect();
                left_out.push(format!(
                    "the column M = {column} (not converged at alpha = {} deg)",
                    names(at)
                ));
                machs.retain(|&m| m != column);
            }
        }
        if alphas.len() < 2 || machs.len() < 2 {
            return Err(format!(
                "{}: a JSBSim table needs at least two angles and two Mach numbers of converged \
                 points; left {} x {}{}",
                plan.name,
                alphas.len(),
                machs.len(),
                if left_out.is_empty() {
                    String::new()
                } else {
                    format!(" after leaving out {}", left_out.join(", "))
                }
            ));
        }
        let values = std::array::from_fn(|c| {
            std::array::from_fn(|t| {
                alphas
                    .iter()
                    .map(|&a| {
                        machs
                            .iter()
                            .map(|&m| cell(a, m).expect("kept cells converged")[c][t])
                            .collect()
                    })
                    .collect()
            })
        });
        Ok(Self {
            name: plan.name.clone(),
            k: plan.k[k_index],
            alphas_deg: alphas,
            machs,
            values,
            left_out,
        })
    }
}

/// The `<aerodynamics>` element of `tables` flown as the wing `wing`; `origin` names the
/// database folder in the header comment.
pub fn database_xml(tables: &DatabaseTables, origin: &str, wing: WingGeometry) -> String {
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\"?>");
    let alphas: Vec<String> = tables.alphas_deg.iter().map(|a| a.to_string()).collect();
    let machs: Vec<String> = tables.machs.iter().map(|m| m.to_string()).collect();
    let header = format!(
        "JSBSim aerodynamics from the aerosens database `{}` in {origin}.\n     \
         Tables in aero/alpha-rad (rows, alpha = {} deg) and velocities/mach (columns,\n     \
         M = {}); JSBSim interpolates bilinearly and holds the edge values outside.\n     \
         C_total = C_basic + C_q q c/(2V) + C_alphadot alpha_dot c/(2V), per rad and per\n     \
         non-dimensional rate; C_q and C_alphadot are separated in the frequency domain at\n     \
         k = {}.\n     \
         Only converged points are tabulated. Left out: {}.\n     \
         Cm is about the pivot, positive nose up: put the aircraft's AERORP at the pivot.\n     \
         The aircraft's metrics must be those of the wing the section was exported for:\n       \
         <wingarea unit=\"FT2\"> {} </wingarea>\n       \
         <chord unit=\"FT\"> {} </chord>",
        tables.name,
        alphas.join(", "),
        machs.join(", "),
        toml_float(tables.k),
        if tables.left_out.is_empty() {
            "nothing (every point converged)".to_owned()
        } else {
            tables.left_out.join("; ")
        },
        number(wing.area_sqft()),
        number(wing.chord_ft()),
    );
    let _ = writeln!(x, "<!-- {} -->", xml::comment(&header));
    let _ = writeln!(x, "<aerodynamics>");
    for (c, name) in COEFFICIENTS.iter().enumerate() {
        for (t, term) in TERMS.iter().enumerate() {
            let _ = write!(
                x,
                "  <function name=\"aero/coefficient/{name}_{term}\">\n    \
                 <description>{name} {}</description>\n    <table>\n      \
                 <independentVar lookup=\"row\">aero/alpha-rad</independentVar>\n      \
                 <independentVar lookup=\"column\">velocities/mach</independentVar>\n      \
                 <tableData>\n        ",
                match *term {
                    "basic" => "of the steady flow".to_owned(),
                    "q" => format!("per q c/(2V) at k = {}", toml_float(tables.k)),
                    _ => format!("per alpha_dot c/(2V) at k = {}", toml_float(tables.k)),
                }
            );
            let header: Vec<String> = tables.machs.iter().map(|&m| number(m)).collect();
            let _ = writeln!(x, "{}", header.join(" "));
            for (row, &alpha) in tables.alphas_deg.iter().enumerate() {
                let cells: Vec<String> = tables.values[c][t][row]
                    .iter()
                    .map(|&v| number(v))
                    .collect();
                let _ = writeln!(
                    x,
                    "        {} {}",
                    number(alpha.to_radians()),
                    cells.join(" ")
                );
            }
            let _ = writeln!(x, "      </tableData>\n    </table>\n  </function>");
        }
        let _ = write!(
            x,
            r#"  <function name="aero/coefficient/{name}_total">
    <description>{name} of the aerosens database (non-dimensional)</description>
    <sum>
      <property>aero/coefficient/{name}_basic</property>
      <product>
        <property>aero/coefficient/{name}_q</property>
        <property>velocities/q-aero-rad_sec</property>
        <property>aero/ci2vel</property>
      </product>
      <product>
        <property>aero/coefficient/{name}_alphadot</property>
        <property>aero/alphadot-rad_sec</property>
        <property>aero/ci2vel</property>
      </product>
    </sum>
  </function>
"#
        );
    }
    x += &super::jsbsim::axes_xml();
    let _ = writeln!(x, "</aerodynamics>");
    x
}
