//! Geometry layer: NACA sections, the O-grid generator, Plot3D files, grid quality.
//!
//! The tests check the geometry against the defining formulas (thickness, closure, wall nodes on
//! the section, far field on its circle), the grid against the `Grid` layout and orientation
//! contract (positive areas, trailing edge at node 0, lower surface first), and the file I/O
//! against exact round trips and one malformed file per failure class.

use std::path::{Path, PathBuf};
use std::time::Instant;

use aerosens::geometry::{
    Grid, GridError, GridQuality, NacaSection, OGridParams, TrailingEdge, check_cells, generate,
    read_plot3d, write_plot3d,
};

/// The sharp trailing edge's unscaled closing point (shared/reference/README.md).
const SHARP_CLOSURE: f64 = 1.008930411365;

fn naca0012(te: TrailingEdge) -> NacaSection {
    NacaSection::from_designation("0012", te).expect("0012 is valid")
}

fn grid(ni: usize, nj: usize, te: TrailingEdge) -> Grid {
    let params = OGridParams {
        ni,
        nj,
        ..OGridParams::default()
    };
    generate(&naca0012(te), &params).expect("grid generation")
}

fn default_grid() -> Grid {
    generate(&naca0012(TrailingEdge::Sharp), &OGridParams::default()).expect("default grid")
}

/// Arc length along the section between parameters `u0 < u1` (composite Simpson, 2000 panels).
fn arc_length(section: &NacaSection, u0: f64, u1: f64) -> f64 {
    let n = 2000;
    let h = (u1 - u0) / n as f64;
    let speed = |u: f64| {
        let d = section.surface_derivative(u);
        d[0].hypot(d[1])
    };
    (0..n)
        .map(|k| {
            let a = u0 + k as f64 * h;
            h / 6.0 * (speed(a) + 4.0 * speed(a + 0.5 * h) + speed(a + h))
        })
        .sum()
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Maximum of `2 y(x)` on a fine sampling and where it is.
fn max_thickness(section: &NacaSection) -> (f64, f64) {
    (0..=200_000)
        .map(|k| {
            let x = k as f64 / 200_000.0;
            (2.0 * section.half_thickness(x), x)
        })
        .fold((0.0, 0.0), |best, t| if t.0 > best.0 { t } else { best })
}

// ---------------------------------------------------------------- sections

#[test]
fn closed_section_is_twelve_percent_thick_at_thirty_percent_chord() {
    let (t, x) = max_thickness(&naca0012(TrailingEdge::Closed));
    assert!((t - 0.12).abs() < 2e-4, "max thickness {t}");
    assert!((x - 0.30).abs() < 0.01, "at x = {x}");
}

/// The sharp section is the original equation scaled uniformly by 1 / 1.00893: in the
/// equation's own units it is 0.12 thick at x = 0.30; at unit chord its thickness ratio is
/// 0.12 / 1.00893 = 0.1189.
#[test]
fn sharp_section_is_twelve_percent_thick_before_rescaling() {
    let section = naca0012(TrailingEdge::Sharp);
    let (t, x) = max_thickness(&section);
    let scale = section.closure_x();
    assert!(
        (t * scale - 0.12).abs() < 2e-4,
        "unscaled thickness {}",
        t * scale
    );
    assert!(
        (x * scale - 0.30).abs() < 0.01,
        "unscaled position {}",
        x * scale
    );
    assert!(
        (t - 0.12 / SHARP_CLOSURE).abs() < 2e-4,
        "unit-chord thickness {t}"
    );
}

#[test]
fn sharp_closure_is_the_published_point_for_every_thickness() {
    for designation in ["0006", "0012", "0021"] {
        let s = NacaSection::from_designation(designation, TrailingEdge::Sharp).unwrap();
        assert!(
            (s.closure_x() - SHARP_CLOSURE).abs() < 1e-12,
            "{designation}: {}",
            s.closure_x()
        );
    }
    assert_eq!(naca0012(TrailingEdge::Closed).closure_x(), 1.0);
}

#[test]
fn both_sections_close_at_the_trailing_edge() {
    for te in [TrailingEdge::Sharp, TrailingEdge::Closed] {
        let s = naca0012(te);
        assert_eq!(s.half_thickness(1.0), 0.0);
        assert_eq!(s.half_thickness(0.0), 0.0);
        assert_eq!(s.surface_point(1.0), [1.0, 0.0]);
        assert_eq!(s.surface_point(-1.0), [1.0, 0.0]);
        // continuous closure: the thickness tends to zero, it does not jump
        let near = s.half_thickness(1.0 - 1e-9);
        assert!((0.0..1e-9).contains(&near), "{te:?}: y(1 - 1e-9) = {near}");
    }
}

#[test]
fn half_thickness_follows_the_equation() {
    let closed = naca0012(TrailingEdge::Closed);
    let sharp = naca0012(TrailingEdge::Sharp);
    let bracket = |x: f64, a4: f64| {
        0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3) + a4 * x.powi(4)
    };
    for &x in &[0.01, 0.1, 0.3, 0.6, 0.9] {
        let y = 0.6 * bracket(x, -0.1036);
        assert!((closed.half_thickness(x) - y).abs() < 1e-15);
        let y = 0.6 * bracket(x * SHARP_CLOSURE, -0.1015) / SHARP_CLOSURE;
        assert!((sharp.half_thickness(x) - y).abs() < 1e-12);
    }
}

#[test]
fn designations_are_parsed_and_bad_ones_rejected() {
    assert_eq!(
        NacaSection::from_designation("NACA 0012", TrailingEdge::Sharp).unwrap(),
        naca0012(TrailingEdge::Sharp)
    );
    assert_eq!(naca0012(TrailingEdge::Sharp).thickness(), 0.12);
    for (designation, needle) in [
        ("2412", "symmetric"),
        ("4415", "symmetric"),
        ("012", "four decimal digits"),
        ("00a2", "four decimal digits"),
        ("00123", "four decimal digits"),
        ("", "four decimal digits"),
        ("0000", "at least 01"),
    ] {
        match NacaSection::from_designation(designation, TrailingEdge::Sharp) {
            Err(e @ GridError::InvalidDesignation { .. }) => {
                let text = e.to_string();
                assert!(
                    text.contains(needle) && text.contains(designation),
                    "{text}"
                );
            }
            other => panic!("{designation:?}: expected InvalidDesignation, got {other:?}"),
        }
    }
}

// ---------------------------------------------------------------- O-grid

/// The `Grid` contract: trailing edge at node 0, lower surface first, leading edge at ni/2.
#[test]
fn default_grid_has_the_documented_layout() {
    let g = default_grid();
    assert_eq!((g.ni, g.nj), (300, 100));
    assert_eq!(g.x.len(), 300 * 101);
    assert_eq!(g.node(0, 0), [1.0, 0.0]);
    assert_eq!(g.node(150, 0), [0.0, 0.0]);
    for i in 1..150 {
        assert!(
            g.node(i, 0)[1] < 0.0,
            "node {i} should be on the lower surface"
        );
        assert!(g.node(300 - i, 0)[1] > 0.0);
        assert!(
            g.node(i + 1, 0)[0] < g.node(i, 0)[0],
            "x decreases along the lower surface"
        );
    }
    check_cells(&g).expect("all cells positive");
}

#[test]
fn grids_are_exactly_symmetric() {
    let g = default_grid();
    for j in 0..=g.nj {
        for i in 1..g.ni {
            let (a, b) = (g.node(i, j), g.node(g.ni - i, j));
            assert_eq!(a[0], b[0]);
            assert_eq!(a[1], -b[1]);
        }
    }
}

#[test]
fn wall_nodes_lie_on_the_section() {
    for te in [TrailingEdge::Sharp, TrailingEdge::Closed] {
        let s = naca0012(te);
        let g = grid(300, 100, te);
        for i in 0..g.ni {
            let [x, y] = g.node(i, 0);
            assert!((0.0..=1.0).contains(&x));
            let err = (y.abs() - s.half_thickness(x)).abs();
            assert!(err < 1e-14, "{te:?} node {i}: ({x}, {y}) off by {err}");
        }
    }
}

#[test]
fn far_field_nodes_lie_on_the_circle() {
    for (ni, nj, radius) in [(300, 100, 50.0), (64, 24, 20.0), (128, 48, 150.0)] {
        let params = OGridParams {
            ni,
            nj,
            far_field_radius: radius,
            ..OGridParams::default()
        };
        let g = generate(&naca0012(TrailingEdge::Sharp), &params).unwrap();
        for i in 0..ni {
            let r = dist(g.node(i, nj), [0.5, 0.0]);
            assert!((r - radius).abs() < 1e-10 * radius, "node {i}: r = {r}");
        }
    }
}

#[test]
fn every_cell_is_positive_on_coarse_default_and_fine_grids() {
    for te in [TrailingEdge::Sharp, TrailingEdge::Closed] {
        for (ni, nj) in [(16, 2), (64, 24), (300, 100), (600, 200)] {
            let g = grid(ni, nj, te);
            check_cells(&g).unwrap_or_else(|e| panic!("{te:?} {ni} x {nj}: {e}"));
        }
    }
}

/// Wall orthogonality against the exact surface normal (not the grid's own tangent estimate).
/// The first layer is an explicit step along the discrete normal (second-order tangent on the
/// unevenly spaced wall nodes), so the only deviation is the discretisation error of that
/// normal: measured 0.157 deg on the default grid. Bound 0.5 deg. (`GridQuality` measures against
/// the same discrete tangent and reads 0 here.)
#[test]
fn first_grid_lines_leave_the_wall_orthogonally() {
    let s = naca0012(TrailingEdge::Sharp);
    let g = default_grid();
    let mut worst: f64 = 0.0;
    for i in 1..g.ni {
        let p0 = g.node(i, 0);
        let p1 = g.node(i, 1);
        let u = p0[0].sqrt().copysign(p0[1]);
        let t = s.surface_derivative(if i == g.ni / 2 { 0.0 } else { u });
        let d = [p1[0] - p0[0], p1[1] - p0[1]];
        let cos = (t[0] * d[0] + t[1] * d[1]) / (t[0].hypot(t[1]) * d[0].hypot(d[1]));
        worst = worst.max((90.0 - cos.clamp(-1.0, 1.0).acos().to_degrees()).abs());
    }
    println!("wall orthogonality against the exact normal: {worst} deg");
    assert!(worst < 0.5, "max deviation {worst} deg");
    // the trailing-edge line leaves along the bisector, the chord line
    let te = g.node(0, 1);
    assert_eq!(te[1], 0.0);
    assert!(te[0] > 1.0);
}

#[test]
fn default_grid_quality_is_in_sensible_ranges() {
    let q = GridQuality::of(&default_grid());
    let text = q.to_string();
    println!("{text}");
    assert!(q.min_area > 1e-6 && q.min_area < 1e-5, "{text}");
    assert!(q.max_area < 10.0, "{text}");
    assert!(q.max_aspect_ratio < 10.0, "{text}");
    // 1.078 in j (geometric growth); 2.18 measured in i at the two cells of the trailing-edge
    // fan in the first layers (the wedge cells widen faster than their neighbours)
    assert!(q.max_stretching_ratio < 2.3, "{text}");
    assert!(q.max_wall_orthogonality_deviation_deg < 0.5, "{text}");
    assert!((q.min_wall_spacing - 0.002).abs() < 1e-12, "{text}");
    assert!((q.max_wall_spacing - 0.002).abs() < 1e-12, "{text}");
    assert!(q.min_far_field_distance > 49.0 && q.max_far_field_distance < 50.0);
    for needle in ["300 x 100", "aspect", "stretching", "orthogonality", "area"] {
        assert!(text.contains(needle), "{text}");
    }
}

#[test]
fn wall_clustering_gives_the_requested_end_spacings() {
    for (le, te) in [(0.002, 0.002), (0.001, 0.004), (0.004, 0.0005)] {
        let params = OGridParams {
            leading_edge_spacing: le,
            trailing_edge_spacing: te,
            ..OGridParams::default()
        };
        let g = generate(&naca0012(TrailingEdge::Sharp), &params).unwrap();
        let half = g.ni / 2;
        let section = naca0012(TrailingEdge::Sharp);
        // surface parameter u = -sqrt(x) on the lower surface, +sqrt(x) on the upper
        let u = |i: usize| g.node(i, 0)[0].sqrt();
        for (u0, u1, want) in [
            (-u(half - 1), 0.0, le),
            (0.0, u(half + 1), le),
            (-1.0, -u(1), te),
            (u(g.ni - 1), 1.0, te),
        ] {
            let got = arc_length(&section, u0, u1);
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "u {u0}..{u1}: {got} vs {want}"
            );
        }
        // and the interior is coarser than both ends
        let mid = dist(g.node(half / 2, 0), g.node(half / 2 + 1, 0));
        assert!(mid > le.max(te));
    }
}

#[test]
fn default_grid_is_generated_in_well_under_a_second() {
    let start = Instant::now();
    let g = default_grid();
    let elapsed = start.elapsed();
    assert_eq!(g.cell_count(), 30_000);
    // 0.01 to 0.02 s measured with opt-level 3; the bound leaves room for a loaded machine
    assert!(elapsed.as_secs_f64() < 1.0, "took {elapsed:?}");
}

fn expect_invalid(params: OGridParams, field: &str, needle: &str) {
    match generate(&naca0012(TrailingEdge::Sharp), &params) {
        Err(e @ GridError::InvalidParameter { .. }) => {
            let GridError::InvalidParameter { field: f, .. } = &e else {
                unreachable!()
            };
            assert_eq!(*f, field, "{e}");
            let text = e.to_string();
            assert!(text.contains(field) && text.contains(needle), "{text}");
        }
        other => panic!("{field}: expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn every_invalid_parameter_class_is_rejected() {
    let d = OGridParams::default();
    expect_invalid(OGridParams { ni: 14, ..d }, "ni", ">= 16");
    expect_invalid(OGridParams { ni: 301, ..d }, "ni", "even");
    expect_invalid(OGridParams { ni: 0, ..d }, "ni", ">= 16");
    expect_invalid(
        OGridParams {
            ni: usize::MAX - 1,
            ..d
        },
        "ni",
        "<= 100000",
    );
    expect_invalid(OGridParams { nj: 1, ..d }, "nj", ">= 2");
    expect_invalid(OGridParams { nj: 0, ..d }, "nj", ">= 2");
    expect_invalid(
        OGridParams {
            ni: 100_000,
            nj: 100_000,
            ..d
        },
        "nj",
        "100 million",
    );
    for bad in [0.0, -50.0, f64::NAN, f64::INFINITY] {
        expect_invalid(
            OGridParams {
                far_field_radius: bad,
                ..d
            },
            "far_field_radius",
            "> 0",
        );
        expect_invalid(
            OGridParams {
                wall_spacing: bad,
                ..d
            },
            "wall_spacing",
            "> 0",
        );
        expect_invalid(
            OGridParams {
                leading_edge_spacing: bad,
                ..d
            },
            "leading_edge_spacing",
            "> 0",
        );
        expect_invalid(
            OGridParams {
                trailing_edge_spacing: bad,
                ..d
            },
            "trailing_edge_spacing",
            "> 0",
        );
    }
    expect_invalid(
        OGridParams {
            far_field_radius: 1.5,
            ..d
        },
        "far_field_radius",
        "far field must lie outside the body",
    );
    expect_invalid(
        OGridParams {
            wall_spacing: 0.5,
            ..d
        },
        "wall_spacing",
        "far field",
    );
    expect_invalid(
        OGridParams {
            leading_edge_spacing: 0.05,
            ..d
        },
        "leading_edge_spacing",
        "uniform wall spacing",
    );
    expect_invalid(
        OGridParams {
            trailing_edge_spacing: 0.05,
            ..d
        },
        "trailing_edge_spacing",
        "uniform wall spacing",
    );
}

// ---------------------------------------------------------------- Plot3D

fn temp_path(dir: &tempfile::TempDir, name: &str) -> PathBuf {
    dir.path().join(name)
}

/// Plot3D text of `g` with the node order of ring j given by `order(i)` for the `idim` file
/// indices, optional block-count line and optional z values, `per_line` values a line.
fn plot3d_text(
    g: &Grid,
    order: impl Fn(usize) -> usize,
    block_line: bool,
    with_z: bool,
    per_line: usize,
) -> String {
    let idim = g.ni + 1;
    let mut s = String::new();
    if block_line {
        s.push_str("1\n");
    }
    if with_z {
        s.push_str(&format!("{} {} 1\n", idim, g.nj + 1));
    } else {
        s.push_str(&format!("{} {}\n", idim, g.nj + 1));
    }
    let mut values = Vec::new();
    for c in 0..if with_z { 3 } else { 2 } {
        for j in 0..=g.nj {
            for i in 0..idim {
                let p = g.node(order(i) % g.ni, j);
                values.push(if c == 2 { 0.0 } else { p[c] });
            }
        }
    }
    for chunk in values.chunks(per_line) {
        let line: Vec<String> = chunk.iter().map(|v| format!("{v:e}")).collect();
        s.push_str(&line.join("   "));
        s.push('\n');
    }
    s
}

fn small_grid() -> Grid {
    grid(32, 8, TrailingEdge::Sharp)
}

#[test]
fn plot3d_round_trip_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = temp_path(&dir, "naca0012.x");
    let g = default_grid();
    write_plot3d(&path, &g).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("1\n301 101\n"));
    let back = read_plot3d(&path).unwrap();
    assert_eq!(back, g);
    for (a, b) in back.x.iter().zip(&g.x).chain(back.y.iter().zip(&g.y)) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}

#[test]
fn plot3d_variants_of_the_layout_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid();
    for (block_line, with_z, per_line) in [(false, false, 1), (true, true, 7), (false, true, 4)] {
        let path = temp_path(&dir, "variant.x");
        std::fs::write(&path, plot3d_text(&g, |i| i, block_line, with_z, per_line)).unwrap();
        assert_eq!(read_plot3d(&path).unwrap(), g);
    }
    // Fortran double-precision exponents
    let path = temp_path(&dir, "fortran.x");
    let text = plot3d_text(&g, |i| i, true, false, 5).replace('e', "D");
    std::fs::write(&path, text).unwrap();
    assert_eq!(read_plot3d(&path).unwrap(), g);
}

/// A file running i the other way (counter-clockwise, upper surface first) comes out with all
/// cells negative; the reader reverses i keeping the trailing edge at node 0.
#[test]
fn plot3d_reversed_i_is_reoriented() {
    let dir = tempfile::tempdir().unwrap();
    let path = temp_path(&dir, "reversed.x");
    let g = small_grid();
    let ni = g.ni;
    std::fs::write(&path, plot3d_text(&g, |i| ni - i, true, false, 5)).unwrap();
    let back = read_plot3d(&path).unwrap();
    assert_eq!(back, g);
    assert_eq!(back.node(0, 0), [1.0, 0.0]);
    assert!(back.node(1, 0)[1] < 0.0, "lower surface first");
}

fn expect_malformed(path: &Path, text: &str, needles: &[&str]) {
    std::fs::write(path, text).unwrap();
    match read_plot3d(path) {
        Err(e @ GridError::Malformed { .. }) => {
            let message = e.to_string();
            assert!(message.contains(&path.display().to_string()), "{message}");
            for needle in needles {
                assert!(message.contains(needle), "`{needle}` not in: {message}");
            }
        }
        other => panic!("expected Malformed {needles:?}, got {other:?}"),
    }
}

#[test]
fn plot3d_non_numeric_token_is_reported_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid();
    let text = plot3d_text(&g, |i| i, true, false, 5);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[6] = lines[6].replacen(' ', " 1.0x3 ", 1);
    expect_malformed(
        &temp_path(&dir, "token.x"),
        &(lines.join("\n") + "\n"),
        &["line 7", "`1.0x3`", "not a number"],
    );
    let bad = text.replacen("1\n33 9", "1\n33 nine", 1);
    expect_malformed(
        &temp_path(&dir, "dims.x"),
        &bad,
        &["line 2", "jdim", "`nine`"],
    );
    let nan = lines[3].replacen(' ', " NaN ", 1);
    lines[3] = nan;
    expect_malformed(
        &temp_path(&dir, "nan.x"),
        &(lines.join("\n") + "\n"),
        &["line 4", "`NaN`", "finite"],
    );
}

#[test]
fn plot3d_wrong_value_count_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid();
    let text = plot3d_text(&g, |i| i, true, false, 1);
    let short: String = text.lines().take(100).map(|l| format!("{l}\n")).collect();
    expect_malformed(
        &temp_path(&dir, "short.x"),
        &short,
        &["found 98", "needs 594"],
    );
    let long = format!("{text}0.5\n");
    expect_malformed(
        &temp_path(&dir, "long.x"),
        &long,
        &["line 597", "unexpected value `0.5`", "after the 594 values"],
    );
    expect_malformed(&temp_path(&dir, "empty.x"), "\n  \n", &["empty file"]);
}

#[test]
fn plot3d_bad_header_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid();
    let body = plot3d_text(&g, |i| i, false, false, 5);
    expect_malformed(
        &temp_path(&dir, "zero.x"),
        "1\n0 9\n",
        &["line 2", "zero dimension"],
    );
    expect_malformed(
        &temp_path(&dir, "blocks.x"),
        &format!("2\n{body}"),
        &["line 1", "block count 2", "single-block"],
    );
    expect_malformed(
        &temp_path(&dir, "kdim.x"),
        &body.replacen("33 9", "33 9 2", 1),
        &["line 1", "kdim = 2"],
    );
    expect_malformed(
        &temp_path(&dir, "dimcount.x"),
        &body.replacen("33 9", "33 9 1 1", 1),
        &["line 1", "dimensions", "found 4 values"],
    );
    expect_malformed(&temp_path(&dir, "tiny.x"), "3 1\n", &["idim >= 4"]);
    expect_malformed(&temp_path(&dir, "lone.x"), "1\n", &["no `idim jdim` line"]);
}

#[test]
fn plot3d_open_o_grid_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid();
    // last i-line not repeated: the file's i = idim - 1 is the node before the closure
    let text = plot3d_text(&g, |i| if i == g.ni { g.ni - 1 } else { i }, true, false, 5);
    expect_malformed(
        &temp_path(&dir, "open.x"),
        &text,
        &["first and last i-lines do not coincide", "j = 0"],
    );
}

#[test]
fn plot3d_far_field_first_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid();
    // j reversed and i reversed: positive areas, but the wall is the last ring
    let flipped = Grid {
        ni: g.ni,
        nj: g.nj,
        x: (0..=g.nj)
            .rev()
            .flat_map(|j| (0..g.ni).map(move |i| (i, j)))
            .map(|(i, j)| g.node((g.ni - i) % g.ni, j)[0])
            .collect(),
        y: (0..=g.nj)
            .rev()
            .flat_map(|j| (0..g.ni).map(move |i| (i, j)))
            .map(|(i, j)| g.node((g.ni - i) % g.ni, j)[1])
            .collect(),
    };
    let path = temp_path(&dir, "inside_out.x");
    write_plot3d(&path, &flipped).unwrap();
    expect_malformed(
        &path,
        &std::fs::read_to_string(&path).unwrap(),
        &["j = 0 must be the wall"],
    );
}

#[test]
fn plot3d_mixed_orientation_is_an_inverted_cell() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = small_grid();
    // fold one node of the second ring across the wall
    let k = g.ni + 5;
    g.y[k] = -g.y[k] * 3.0;
    let path = temp_path(&dir, "folded.x");
    write_plot3d(&path, &g).unwrap();
    match read_plot3d(&path) {
        Err(GridError::InvertedCell { j: 0, .. }) => {}
        other => panic!("expected InvertedCell, got {other:?}"),
    }
}

#[test]
fn plot3d_missing_file_is_an_io_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = temp_path(&dir, "missing.x");
    match read_plot3d(&path) {
        Err(e @ GridError::Io { .. }) => {
            assert!(e.to_string().contains("missing.x"), "{e}");
        }
        other => panic!("expected Io, got {other:?}"),
    }
}

/// The scenario's default grids form a refinement family: from 150 x 50 to 300 x 100 to
/// 600 x 200 the first cell height at the wall and the wall intervals at the leading and
/// trailing edges halve, and the 300 x 100 grid keeps its 0.002 chords.
#[test]
fn default_spacings_refine_with_the_cell_counts() {
    use aerosens::driver::build_grid;
    use aerosens::scenario::Scenario;
    let text = "[case]\nname = \"g\"\n[flow]\nmach = 0.5\nalpha_deg = 0.0\n";
    let measure = |ni: usize, nj: usize| {
        let sets = [format!("grid.ni={ni}"), format!("grid.nj={nj}")];
        let scenario = Scenario::from_toml_str_with_overrides(text, "g.toml", &sets).unwrap();
        let grid = build_grid(&scenario).unwrap();
        let length = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        // The trailing edge is node 0, the leading edge node ni / 2.
        let le = grid.ni / 2;
        [
            aerosens::geometry::GridQuality::of(&grid).min_wall_spacing,
            length(grid.node(le, 0), grid.node(le + 1, 0)),
            length(grid.node(0, 0), grid.node(1, 0)),
        ]
    };
    let (coarse, reference, fine) = (measure(150, 50), measure(300, 100), measure(600, 200));
    println!("150 x 50 {coarse:?}\n300 x 100 {reference:?}\n600 x 200 {fine:?}");
    for (what, c, r, f) in [
        ("wall spacing", coarse[0], reference[0], fine[0]),
        ("leading-edge interval", coarse[1], reference[1], fine[1]),
        ("trailing-edge interval", coarse[2], reference[2], fine[2]),
    ] {
        for ratio in [c / r, r / f] {
            assert!((ratio - 2.0).abs() < 0.1, "{what}: ratio {ratio}");
        }
    }
    assert!((reference[1] / 0.002 - 1.0).abs() < 0.05, "{reference:?}");
}
