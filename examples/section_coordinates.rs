//! Writes the analytic NACA 0012 and NACA 2412 (sharp trailing edge) as coordinate files, 129
//! points at cosine spacing of the thickness stations: `models/sections/naca0012.dat` and
//! `naca0012_lednicer.dat` (the Selig and the Lednicer format) and `naca2412.dat` (Selig) were
//! written by this example.
//!
//! `cargo run --example section_coordinates -- DIR` (default: the current folder)

use std::path::PathBuf;

use aerosens::geometry::coordinates::{format_lednicer, format_selig};
use aerosens::geometry::{Airfoil, NacaDesignation, NacaSection, TrailingEdge};

/// Intervals per surface: 65 points each, the leading edge shared.
const INTERVALS: usize = 64;

/// The name line records where the points come from.
fn name(designation: &str, kind: &str) -> String {
    format!(
        "NACA {designation} sharp trailing edge, analytic (aerosens {kind}), cosine spacing: \
         cargo run --example section_coordinates"
    )
}

fn main() -> anyhow::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let naca0012 = NacaSection::new(0.12, TrailingEdge::Sharp)?;
    let points = naca0012.cosine_spaced_points(INTERVALS);
    let upper: Vec<[f64; 2]> = points[..=INTERVALS].iter().rev().copied().collect();
    let lower = &points[INTERVALS..];
    let symmetric = name("0012", "NacaSection");
    std::fs::write(dir.join("naca0012.dat"), format_selig(&symmetric, &points))?;
    std::fs::write(
        dir.join("naca0012_lednicer.dat"),
        format_lednicer(&symmetric, &upper, lower),
    )?;
    let Airfoil::Cambered(naca2412) =
        Airfoil::naca(NacaDesignation::parse("2412")?, TrailingEdge::Sharp)?
    else {
        anyhow::bail!("the NACA 2412 is cambered");
    };
    std::fs::write(
        dir.join("naca2412.dat"),
        format_selig(
            &name("2412", "CamberedNaca"),
            &naca2412.cosine_spaced_points(INTERVALS),
        ),
    )?;
    Ok(())
}
