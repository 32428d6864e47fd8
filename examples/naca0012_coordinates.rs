//! Writes the analytic NACA 0012 (sharp trailing edge) as coordinate files, 129 points at cosine
//! spacing, in the Selig and the Lednicer format: `models/sections/naca0012.dat` and
//! `naca0012_lednicer.dat` were written by this example.
//!
//! `cargo run --example naca0012_coordinates -- DIR` (default: the current folder)

use std::path::PathBuf;

use aerosens::geometry::coordinates::{format_lednicer, format_selig};
use aerosens::geometry::{NacaSection, TrailingEdge};

/// Intervals per surface: 65 points each, the leading edge shared.
const INTERVALS: usize = 64;
/// The name line records where the points come from.
const NAME: &str = "NACA 0012 sharp trailing edge, analytic (aerosens NacaSection), cosine \
                    spacing: cargo run --example naca0012_coordinates";

fn main() -> anyhow::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let section = NacaSection::new(0.12, TrailingEdge::Sharp)?;
    let points = section.cosine_spaced_points(INTERVALS);
    let upper: Vec<[f64; 2]> = points[..=INTERVALS].iter().rev().copied().collect();
    let lower = &points[INTERVALS..];
    std::fs::write(dir.join("naca0012.dat"), format_selig(NAME, &points))?;
    std::fs::write(
        dir.join("naca0012_lednicer.dat"),
        format_lednicer(NAME, &upper, lower),
    )?;
    Ok(())
}
