//! Airfoil coordinate files in the two exchange formats, detected from the file.
//!
//! - **Selig**: a name line, then one `x y` pair per line from the trailing edge over the upper
//!   surface round the leading edge and back to the trailing edge over the lower surface.
//! - **Lednicer**: a name line, a line with the point counts of the upper and the lower surface
//!   (e.g. `65. 65.`), then the upper surface from the leading to the trailing edge and the lower
//!   surface from the leading to the trailing edge, each block after a blank line.
//!
//! The format is Lednicer when the first pair after the name line is two whole numbers both at
//! least 2 (no trailing-edge point of a Selig file looks like that). Blank lines are ignored in a
//! Selig file. Whitespace separates the numbers.
//!
//! The points are checked as a section before they are accepted; each failure is a
//! [`GridError::SectionFile`] naming the file and the line: an empty file, a name line but no
//! numbers, a line that is not two finite numbers, fewer than [`SectionCoordinates::MIN_POINTS`]
//! points, a point that repeats the one before it, Lednicer counts that do not match the blocks,
//! one surface only, a chordwise position that is not strictly monotone along a surface, surfaces
//! that cross, and zero thickness. Positions are checked in the chord frame: the trailing edge is
//! the midpoint of the first and the last point, the leading edge the point farthest from it,
//! the chordwise position the projection on the line between them. There is no tolerance at the
//! nose: none was needed, the NACA 0012 and the cambered 2412 at cosine spacing (129 points, the
//! first neighbours of the nose at 6e-4 chords) are strictly monotone in that frame (tests).

use std::path::Path;

use super::GridError;

/// Which exchange format a coordinate file is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoordinateFormat {
    /// One list from the trailing edge over the upper surface to the trailing edge over the lower.
    Selig,
    /// Point counts, then the upper and the lower surface, each from the leading edge.
    Lednicer,
}

/// The validated points of a coordinate file, in Selig order (trailing edge, upper surface,
/// leading edge, lower surface, trailing edge), in the file's units and frame. A leading-edge
/// point that both Lednicer surfaces give is kept once.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionCoordinates {
    name: String,
    format: CoordinateFormat,
    points: Vec<[f64; 2]>,
}

/// A point with the 1-based line it was read from.
type Numbered = (usize, [f64; 2]);

impl SectionCoordinates {
    /// Fewest points accepted (a spline through fewer cannot resolve a nose).
    pub const MIN_POINTS: usize = 20;

    /// Reads and validates the coordinate file at `path`.
    pub fn read(path: &Path) -> Result<Self, GridError> {
        let text = std::fs::read_to_string(path).map_err(|source| GridError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates the text of a coordinate file; `path` names it in the errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, GridError> {
        let fail = |line: usize, message: String| GridError::SectionFile {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .skip_while(|(_, l)| l.is_empty());
        let Some((name_line, name)) = lines.next() else {
            return Err(fail(1, "the file is empty".into()));
        };
        // Blocks of consecutive number lines, separated by blank lines.
        let mut blocks: Vec<Vec<Numbered>> = Vec::new();
        let mut in_block = false;
        for (line, content) in lines {
            if content.is_empty() {
                in_block = false;
                continue;
            }
            let pair = parse_pair(content).map_err(|message| fail(line, message))?;
            if !in_block {
                blocks.push(Vec::new());
                in_block = true;
            }
            blocks
                .last_mut()
                .expect("a block was opened")
                .push((line, pair));
        }
        let Some(&(first_line, first)) = blocks.first().and_then(|b| b.first()) else {
            return Err(fail(
                name_line + 1,
                format!("no coordinates after the name line `{name}`"),
            ));
        };
        let is_count = |v: f64| v >= 2.0 && v.fract() == 0.0;
        let (format, points) = if is_count(first[0]) && is_count(first[1]) {
            blocks[0].remove(0);
            blocks.retain(|b| !b.is_empty());
            let points = lednicer_points(&blocks, (first_line, first), &fail)?;
            (CoordinateFormat::Lednicer, points)
        } else {
            (CoordinateFormat::Selig, blocks.concat())
        };
        validate(&points, &fail)?;
        Ok(Self {
            name: name.to_string(),
            format,
            points: points.into_iter().map(|(_, p)| p).collect(),
        })
    }

    /// The name line.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The format the file was in.
    pub fn format(&self) -> CoordinateFormat {
        self.format
    }

    /// The points in Selig order, as in the file.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }
}

/// The text of a Selig file: `name`, then `points` (in Selig order) one per line with eight
/// decimals.
pub fn format_selig(name: &str, points: &[[f64; 2]]) -> String {
    let mut text = format!("{name}\n");
    for p in points {
        text.push_str(&format_point(*p));
    }
    text
}

/// The text of a Lednicer file: `name`, the counts, and the `upper` and `lower` surfaces (each
/// from the leading to the trailing edge) with eight decimals.
pub fn format_lednicer(name: &str, upper: &[[f64; 2]], lower: &[[f64; 2]]) -> String {
    let mut text = format!("{name}\n{}. {}.\n", upper.len(), lower.len());
    for surface in [upper, lower] {
        text.push('\n');
        for p in surface {
            text.push_str(&format_point(*p));
        }
    }
    text
}

fn format_point(p: [f64; 2]) -> String {
    format!("{:11.8} {:11.8}\n", p[0], p[1])
}

/// Two finite numbers separated by whitespace.
fn parse_pair(content: &str) -> Result<[f64; 2], String> {
    let wrong = || format!("expected two finite numbers `x y`, found `{content}`");
    let mut fields = content.split_whitespace();
    let (Some(a), Some(b), None) = (fields.next(), fields.next(), fields.next()) else {
        return Err(wrong());
    };
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) if x.is_finite() && y.is_finite() => Ok([x, y]),
        _ => Err(wrong()),
    }
}

/// The two Lednicer blocks, checked against the counts, merged into Selig order.
fn lednicer_points(
    blocks: &[Vec<Numbered>],
    (count_line, counts): Numbered,
    fail: &impl Fn(usize, String) -> GridError,
) -> Result<Vec<Numbered>, GridError> {
    match blocks {
        [] => Err(fail(
            count_line + 1,
            "no coordinates after the Lednicer count line".into(),
        )),
        [only] => Err(fail(
            only.last().map_or(count_line, |p| p.0),
            "one surface only: a Lednicer file needs the upper and the lower surface, each block \
             after a blank line"
                .into(),
        )),
        [upper, lower] => {
            for (block, count, surface) in
                [(upper, counts[0], "upper"), (lower, counts[1], "lower")]
            {
                if block.len() as f64 != count {
                    return Err(fail(
                        count_line,
                        format!(
                            "the count line gives {count} {surface}-surface points, the file has \
                             {} (lines {} to {})",
                            block.len(),
                            block[0].0,
                            block[block.len() - 1].0
                        ),
                    ));
                }
            }
            let mut points: Vec<Numbered> = upper.iter().rev().copied().collect();
            let shared_nose = upper[0].1 == lower[0].1;
            points.extend(&lower[usize::from(shared_nose)..]);
            Ok(points)
        }
        [_, _, third, ..] => Err(fail(
            third[0].0,
            "a third block of points; a Lednicer file has two, the upper and the lower surface"
                .into(),
        )),
    }
}

/// The checks of the module documentation on points in Selig order.
fn validate(
    points: &[Numbered],
    fail: &impl Fn(usize, String) -> GridError,
) -> Result<(), GridError> {
    let n = points.len();
    let last_line = points[n - 1].0;
    if n < SectionCoordinates::MIN_POINTS {
        return Err(fail(
            last_line,
            format!(
                "only {n} points; at least {} are needed",
                SectionCoordinates::MIN_POINTS
            ),
        ));
    }
    for w in points.windows(2) {
        if w[0].1 == w[1].1 {
            let (a, b) = (w[0].0.min(w[1].0), w[0].0.max(w[1].0));
            return Err(fail(b, format!("repeats the point of line {a}")));
        }
    }
    let p = |i: usize| points[i].1;
    let te = [0.5 * (p(0)[0] + p(n - 1)[0]), 0.5 * (p(0)[1] + p(n - 1)[1])];
    let distance = |q: [f64; 2]| (q[0] - te[0]).hypot(q[1] - te[1]);
    let le = (0..n).fold(0, |best, i| {
        if distance(p(i)) > distance(p(best)) {
            i
        } else {
            best
        }
    });
    if le == 0 || le == n - 1 {
        return Err(fail(
            last_line,
            "one surface only: the points do not turn round a leading edge (the point farthest \
             from the trailing edge is an end of the list)"
                .into(),
        ));
    }
    // Chord frame: xi along the chord from the leading edge, eta normal to it (upper positive).
    let chord = distance(p(le));
    let axis = [(te[0] - p(le)[0]) / chord, (te[1] - p(le)[1]) / chord];
    let frame: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let d = [p(i)[0] - p(le)[0], p(i)[1] - p(le)[1]];
            [
                (d[0] * axis[0] + d[1] * axis[1]) / chord,
                (axis[0] * d[1] - axis[1] * d[0]) / chord,
            ]
        })
        .collect();
    for i in 1..n {
        let (surface, monotone) = if i <= le {
            ("upper", frame[i][0] < frame[i - 1][0])
        } else {
            ("lower", frame[i][0] > frame[i - 1][0])
        };
        if !monotone {
            return Err(fail(
                points[i].0,
                format!(
                    "x/c = {:.6} after x/c = {:.6} at line {}: the chordwise position must grow \
                     strictly from the leading to the trailing edge along the {surface} surface",
                    frame[i][0],
                    frame[i - 1][0],
                    points[i - 1].0
                ),
            ));
        }
    }
    let upper: Vec<[f64; 2]> = frame[..=le].iter().rev().copied().collect();
    let lower = &frame[le..];
    // Thickness at every interior point of either surface, the other surface interpolated.
    let mut thickest = 0.0_f64;
    for (i, q) in frame.iter().enumerate() {
        let (other, sign) = if i < le {
            (lower, 1.0)
        } else {
            (&upper[..], -1.0)
        };
        let Some(eta) = interpolate(other, q[0]) else {
            continue;
        };
        let thickness = sign * (q[1] - eta);
        if thickness < 0.0 {
            return Err(fail(
                points[i].0,
                format!(
                    "the surfaces cross: the upper surface lies {:.3e} chords below the lower at \
                     x/c = {:.6}",
                    -thickness, q[0]
                ),
            ));
        }
        thickest = thickest.max(thickness);
    }
    if thickest == 0.0 {
        return Err(fail(
            points[le].0,
            "zero thickness: the upper and the lower surface coincide".into(),
        ));
    }
    Ok(())
}

/// Linear interpolation of `eta(xi)` on a surface with increasing `xi`; `None` outside it or at
/// its ends, where the thickness is the nose or the trailing-edge gap.
fn interpolate(surface: &[[f64; 2]], xi: f64) -> Option<f64> {
    let k = surface.partition_point(|q| q[0] < xi);
    if k == 0 || k >= surface.len() || !(xi > surface[0][0] && xi < surface[surface.len() - 1][0]) {
        return None;
    }
    let (a, b) = (surface[k - 1], surface[k]);
    Some(a[1] + (b[1] - a[1]) * (xi - a[0]) / (b[0] - a[0]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Airfoil, NacaDesignation, NacaSection, TrailingEdge};

    /// A good Selig file of 25 points: line 1 the name, lines 2 to 14 the upper surface from the
    /// trailing edge (line 2) to the leading edge (line 14), lines 15 to 26 the lower surface.
    fn selig_lines() -> Vec<String> {
        let naca = NacaSection::new(0.12, TrailingEdge::Sharp).unwrap();
        format_selig("test", &naca.cosine_spaced_points(12))
            .lines()
            .map(String::from)
            .collect()
    }

    fn error_of(text: &str) -> String {
        SectionCoordinates::parse(text, Path::new("bad.dat"))
            .unwrap_err()
            .to_string()
    }

    /// The error of the Selig file with `line` (1-based) replaced by `content`.
    fn error_with_line(line: usize, content: &str) -> String {
        let mut lines = selig_lines();
        lines[line - 1] = content.into();
        error_of(&lines.join("\n"))
    }

    fn assert_names(error: &str, line: usize, what: &str) {
        let prefix = format!("bad.dat, line {line}: ");
        assert!(
            error.starts_with(&prefix) && error.contains(what) && !error.contains('\n'),
            "expected `{prefix}...{what}...`, got `{error}`"
        );
    }

    #[test]
    fn good_selig_and_lednicer_files_are_read() {
        let lines = selig_lines();
        let selig = SectionCoordinates::parse(&lines.join("\n"), Path::new("a.dat")).unwrap();
        assert_eq!(selig.format(), CoordinateFormat::Selig);
        assert_eq!(selig.name(), "test");
        assert_eq!(selig.points().len(), 25);
        let upper: Vec<[f64; 2]> = selig.points()[..=12].iter().rev().copied().collect();
        let text = format_lednicer("test", &upper, &selig.points()[12..]);
        let lednicer = SectionCoordinates::parse(&text, Path::new("b.dat")).unwrap();
        assert_eq!(lednicer.format(), CoordinateFormat::Lednicer);
        assert_eq!(lednicer.points(), selig.points());
    }

    #[test]
    fn shipped_files_are_the_analytic_naca0012_to_their_eight_decimals() {
        let naca = NacaSection::new(0.12, TrailingEdge::Sharp).unwrap();
        let exact = naca.cosine_spaced_points(64);
        for text in [
            include_str!("../../models/sections/naca0012.dat"),
            include_str!("../../models/sections/naca0012_lednicer.dat"),
        ] {
            let file = SectionCoordinates::parse(text, Path::new("naca0012.dat")).unwrap();
            assert_eq!(file.points().len(), exact.len());
            for (p, q) in file.points().iter().zip(&exact) {
                assert!((p[0] - q[0]).abs() <= 5e-9 && (p[1] - q[1]).abs() <= 5e-9);
            }
        }
    }

    #[test]
    fn shipped_naca2412_is_the_cambered_equation_to_its_eight_decimals() {
        let designation = NacaDesignation::parse("2412").unwrap();
        let Ok(Airfoil::Cambered(naca)) = Airfoil::naca(designation, TrailingEdge::Sharp) else {
            panic!("the 2412 is cambered");
        };
        let exact = naca.cosine_spaced_points(64);
        let text = include_str!("../../models/sections/naca2412.dat");
        let file = SectionCoordinates::parse(text, Path::new("naca2412.dat")).unwrap();
        assert_eq!(file.points().len(), exact.len());
        for (p, q) in file.points().iter().zip(&exact) {
            assert!((p[0] - q[0]).abs() <= 5e-9 && (p[1] - q[1]).abs() <= 5e-9);
        }
    }

    /// The other shipped files pass every check: the 64A010 in the Lednicer format with its
    /// blunt trailing edge and 26 stations a surface, the RAE 2822 in the Selig format.
    #[test]
    fn shipped_published_sections_are_read() {
        let a010 = SectionCoordinates::parse(
            include_str!("../../models/sections/naca64a010_lednicer.dat"),
            Path::new("naca64a010_lednicer.dat"),
        )
        .unwrap();
        assert_eq!(a010.format(), CoordinateFormat::Lednicer);
        assert_eq!(a010.points().len(), 51);
        let rae = SectionCoordinates::parse(
            include_str!("../../models/sections/rae2822.dat"),
            Path::new("rae2822.dat"),
        )
        .unwrap();
        assert_eq!(rae.format(), CoordinateFormat::Selig);
        assert_eq!(rae.points().len(), 129);
    }

    #[test]
    fn files_are_read_from_disk_and_a_missing_one_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("naca0012.dat");
        let text = include_str!("../../models/sections/naca0012.dat");
        std::fs::write(&path, text).unwrap();
        let read = SectionCoordinates::read(&path).unwrap();
        assert_eq!(read, SectionCoordinates::parse(text, &path).unwrap());
        let missing = dir.path().join("missing.dat");
        let error = SectionCoordinates::read(&missing).unwrap_err();
        assert!(matches!(error, GridError::Io { .. }));
        assert!(error.to_string().contains("missing.dat"));
    }

    #[test]
    fn empty_file_is_refused() {
        assert_names(&error_of(""), 1, "empty");
        assert_names(&error_of("  \n\n"), 1, "empty");
    }

    #[test]
    fn name_line_without_numbers_is_refused() {
        assert_names(&error_of("NACA 0012\n\n"), 2, "no coordinates");
    }

    #[test]
    fn line_that_is_not_two_finite_numbers_is_refused() {
        for bad in [
            "0.5 NaN",
            "inf 0.01",
            "0.5 -infinity",
            "upper surface",
            "0.5",
            "0.1 0.2 0.3",
        ] {
            assert_names(&error_with_line(5, bad), 5, "two finite numbers");
        }
    }

    #[test]
    fn fewer_than_twenty_points_are_refused() {
        let lines = selig_lines();
        assert_names(&error_of(&lines[..15].join("\n")), 15, "only 14 points");
    }

    #[test]
    fn repeated_point_is_refused() {
        let mut lines = selig_lines();
        lines.insert(6, lines[5].clone());
        assert_names(
            &error_of(&lines.join("\n")),
            7,
            "repeats the point of line 6",
        );
    }

    #[test]
    fn lednicer_counts_must_match_the_points() {
        let lines = selig_lines();
        let selig = SectionCoordinates::parse(&lines.join("\n"), Path::new("a.dat")).unwrap();
        let upper: Vec<[f64; 2]> = selig.points()[..=12].iter().rev().copied().collect();
        let text = format_lednicer("test", &upper, &selig.points()[12..]);
        let miscounted = text.replacen("13. 13.", "13. 12.", 1);
        assert_names(
            &error_of(&miscounted),
            2,
            "12 lower-surface points, the file has 13",
        );
        let upper_only: String = text.lines().take(16).collect::<Vec<_>>().join("\n");
        assert_names(&error_of(&upper_only), 16, "one surface only");
    }

    #[test]
    fn one_surface_selig_file_is_refused() {
        let naca = NacaSection::new(0.12, TrailingEdge::Sharp).unwrap();
        let upper = &naca.cosine_spaced_points(24)[..=24];
        assert_names(
            &error_of(&format_selig("upper", upper)),
            26,
            "one surface only",
        );
    }

    #[test]
    fn non_monotone_chordwise_position_is_refused() {
        let mut lines = selig_lines();
        lines.swap(4, 5);
        assert_names(&error_of(&lines.join("\n")), 6, "upper surface");
        let mut lines = selig_lines();
        lines.swap(19, 20);
        assert_names(&error_of(&lines.join("\n")), 21, "lower surface");
    }

    #[test]
    fn crossing_surfaces_are_refused() {
        let lines = selig_lines();
        let x: f64 = lines[7].split_whitespace().next().unwrap().parse().unwrap();
        assert_names(
            &error_with_line(8, &format!("{x} -0.2")),
            8,
            "surfaces cross",
        );
    }

    #[test]
    fn zero_thickness_is_refused() {
        let flat: Vec<String> = selig_lines()
            .iter()
            .skip(1)
            .map(|l| format!("{} 0", l.split_whitespace().next().unwrap()))
            .collect();
        let text = format!("flat plate\n{}", flat.join("\n"));
        assert_names(&error_of(&text), 14, "zero thickness");
    }
}
