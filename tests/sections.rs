//! Sections beyond the symmetric NACA four-digit ones, through the whole run: cambered NACA
//! sections from their equations and any section from a coordinate file (Selig or Lednicer),
//! checked against the analytic section, thin-airfoil theory and each other; bad coordinate
//! files refused naming the file and the line.

use std::path::{Path, PathBuf};

mod common;
use common::{COARSE_GRID, aerosens, assert_bad_input, assert_success, run, summary};

use aerosens::checkpoint::content_digest;
use aerosens::geometry::coordinates::format_lednicer;
use aerosens::geometry::{
    Airfoil, ClosedSurface, MeanLine, NacaDesignation, OGridParams, SectionCoordinates,
    SquareGridParams, TrailingEdge, conformal, ogrid,
};
use aerosens::rom::ModelFile;

fn repository(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn scenario(name: &str) -> String {
    repository(&format!("scenarios/{name}"))
        .display()
        .to_string()
}

fn coordinates_of(file: &str) -> String {
    format!(
        "geometry.coordinates={}",
        repository(&format!("models/sections/{file}")).display()
    )
}

/// The reference case (NACA 0012, M = 0.5, alpha = 5 deg, pitch and plunge about c/4, k =
/// 0.0814, 300 x 100 cells) with the section read from the shipped Selig file (129 points,
/// eight decimals) against the analytic section on the same grid size. Measured: steady Cl
/// 3.1e-5 apart, Cm 6.4e-4, Cd 1.2 %; the in-phase Cl of pitch 1.0e-4, the pitch damping of
/// Cl 6.1e-4, of Cm 9.2e-4, the plunge damping of Cl 4.2e-4 (the default leading-edge
/// spacing follows the spline's leading-edge radius, 2.7 % below the equation's). The bound on Cl is 0.2 %; the
/// damping derivatives are held to 0.2 % and 0.5 %, Cd (spurious, numerical drag) to 3 %.
#[test]
fn the_naca0012_from_a_selig_file_gives_the_analytic_loads_and_derivatives() {
    let dir = tempfile::tempdir().unwrap();
    let frequency = [
        "frequency_response.k=[0.0814]",
        "frequency_response.static_alpha_deg=[]",
        "frequency_response.taylor=false",
        "solver.threads=2",
    ];
    let (analytic, file) = (dir.path().join("analytic"), dir.path().join("file"));
    assert_success(&run(
        &scenario("paper_frequency.toml"),
        &analytic,
        frequency,
    ));
    let from_file = [
        "geometry.section=file".to_owned(),
        coordinates_of("naca0012.dat"),
    ];
    let overrides = frequency.iter().map(|s| s.to_string()).chain(from_file);
    assert_success(&run(&scenario("paper_frequency.toml"), &file, overrides));
    let (a, b) = (summary(&analytic), summary(&file));
    let compare = |what: &str, x: f64, y: f64, bound: f64| {
        let relative = (y / x - 1.0).abs();
        println!("{what}: analytic {x:.6}, file {y:.6}, relative {relative:.1e}");
        assert!(relative < bound, "{what}: {x} against {y}");
    };
    let number = |s: &serde_json::Value, key: &str| s[key].as_f64().unwrap();
    compare("Cl", number(&a, "cl"), number(&b, "cl"), 2e-3);
    compare("Cm", number(&a, "cm"), number(&b, "cm"), 5e-3);
    compare("Cd", number(&a, "cd"), number(&b, "cd"), 3e-2);
    let response = |s: &serde_json::Value, motion: &str, key: &str| {
        s["frequency_response"][0][motion][key]
            .as_f64()
            .unwrap_or_else(|| panic!("{motion} {key}: {}", s["frequency_response"][0]))
    };
    for (motion, key, bound) in [
        ("pitch", "cl_in_phase", 2e-3),
        ("pitch", "cl_damping", 2e-3),
        ("pitch", "cm_damping", 5e-3),
        ("plunge", "cl_damping", 2e-3),
    ] {
        let what = format!("{motion} {key}");
        compare(
            &what,
            response(&a, motion, key),
            response(&b, motion, key),
            bound,
        );
    }
}

/// Thin-airfoil theory's zero-lift angle, `alpha_L0 = -1/pi int_0^pi dy_c/dx (cos theta - 1)
/// dtheta` with `x = (1 - cos theta) / 2`, by the midpoint rule on 20000 intervals: -2.0772
/// deg for the 2412 mean line.
fn thin_airfoil_zero_lift_angle_deg(line: &MeanLine) -> f64 {
    let n = 20_000;
    let h = std::f64::consts::PI / n as f64;
    let integral: f64 = (0..n)
        .map(|i| {
            let theta = (i as f64 + 0.5) * h;
            line.at(0.5 * (1.0 - theta.cos()))[1] * (theta.cos() - 1.0) * h
        })
        .sum();
    (-integral / std::f64::consts::PI).to_degrees()
}

/// NACA 2412 at M = 0.3 on a 128 x 48 O-grid: the lift through zero between alpha = -2.5 and
/// -1.5 deg puts the zero-lift angle at -2.090 deg (measured; -2.123 on 300 x 100), within
/// 0.15 deg of thin-airfoil theory's -2.077 deg, which compressibility does not move (the
/// Prandtl-Glauert factor scales the lift, not its zero). The lift slope is 1.116 times the
/// Prandtl-Glauert thin-airfoil value 2 pi / sqrt(1 - M^2) (1.110 on 300 x 100): the 12 %
/// thickness raises it, by about 0.8 t for the four-digit sections. A mean line of the wrong
/// sign or a chord taken from the surface's farthest point (0.09 deg off for this section)
/// would fail the first bound.
#[test]
fn naca2412_zero_lift_angle_is_thin_airfoil_theorys() {
    let designation = NacaDesignation::parse("naca2412").unwrap();
    let theory = thin_airfoil_zero_lift_angle_deg(&designation.mean_line().unwrap());
    assert!((theory + 2.077).abs() < 5e-4, "{theory}");
    let dir = tempfile::tempdir().unwrap();
    let lift = |alpha: f64| {
        let out = dir.path().join(format!("alpha{alpha}"));
        let alpha = format!("flow.alpha_deg={alpha}");
        let overrides = [
            "geometry.section=naca2412",
            "flow.mach=0.3",
            &alpha,
            "grid.ni=128",
            "grid.nj=48",
        ];
        assert_success(&run(&scenario("naca0012_steady.toml"), &out, overrides));
        summary(&out)["cl"].as_f64().unwrap()
    };
    let (low, high) = (lift(-2.5), lift(-1.5));
    let slope = high - low;
    let zero_lift = -2.5 - low / slope;
    let prandtl_glauert = 2.0 * std::f64::consts::PI / (1.0 - 0.09_f64).sqrt();
    let ratio = slope.to_degrees() / prandtl_glauert;
    println!(
        "alpha_L0 {zero_lift:.4} deg (theory {theory:.4}); slope {:.4} per rad, {ratio:.4} x PG",
        slope.to_degrees()
    );
    assert!((zero_lift - theory).abs() < 0.15, "{zero_lift}");
    assert!((1.0..1.2).contains(&ratio), "{ratio}");
}

/// The NACA 2412 written in the two formats: the Lednicer file (upper and lower surface from
/// the leading edge, the nose point in both) reads into the same points as the Selig file,
/// and the two give the same O-grid and the same square grid, node for node.
#[test]
fn a_lednicer_and_a_selig_file_of_one_section_give_the_same_grids() {
    let selig = repository("models/sections/naca2412.dat");
    let points = SectionCoordinates::read(&selig).unwrap().points().to_vec();
    let nose = points.len() / 2;
    let upper: Vec<[f64; 2]> = points[..=nose].iter().rev().copied().collect();
    let dir = tempfile::tempdir().unwrap();
    let lednicer = dir.path().join("naca2412_lednicer.dat");
    std::fs::write(
        &lednicer,
        format_lednicer("NACA 2412", &upper, &points[nose..]),
    )
    .unwrap();
    let (a, b) = (
        Airfoil::read(&selig).unwrap(),
        Airfoil::read(&lednicer).unwrap(),
    );
    let o_grid = OGridParams::for_section(&a, 128, 48, 50.0);
    assert_eq!(
        ogrid::generate(&a, &o_grid).unwrap(),
        ogrid::generate(&b, &o_grid).unwrap()
    );
    let square = SquareGridParams {
        n: 64,
        ..SquareGridParams::default()
    };
    assert_eq!(
        conformal::generate(&a, &square).unwrap(),
        conformal::generate(&b, &square).unwrap()
    );
}

/// The distance of `p` from `surface`: the nearest of 4001 parameters, then Gauss-Newton steps.
fn distance_to_surface(surface: &impl ClosedSurface, p: [f64; 2]) -> f64 {
    let gap = |u: f64| {
        let q = surface.surface_point(u);
        (p[0] - q[0]).hypot(p[1] - q[1])
    };
    let mut u = (0..=4000)
        .map(|k| -1.0 + k as f64 / 2000.0)
        .fold(0.0, |best, u| if gap(u) < gap(best) { u } else { best });
    for _ in 0..20 {
        let (q, d) = (surface.surface_point(u), surface.surface_derivative(u));
        let step = ((p[0] - q[0]) * d[0] + (p[1] - q[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]);
        u = (u + step).clamp(-1.0, 1.0);
    }
    gap(u)
}

/// The O-grid of a cambered section from its equations: the wall nodes lie on the section
/// (not on a mirrored one), the leading edge at node ni / 2 and the trailing edge at node 0,
/// every cell positive; and the wall nodes of the grid of the same section read from its
/// coordinate file (129 points, eight decimals) lie on the equation's surface.
#[test]
fn the_o_grid_of_a_cambered_section_follows_its_surface() {
    let naca = Airfoil::naca(NacaDesignation::parse("2412").unwrap(), TrailingEdge::Sharp).unwrap();
    let params = OGridParams::for_section(&naca, 128, 48, 50.0);
    let grid = ogrid::generate(&naca, &params).unwrap();
    assert_eq!(grid.node(0, 0), [1.0, 0.0]);
    assert_eq!(grid.node(64, 0), [0.0, 0.0]);
    let (upper, lower) = (grid.node(96, 0), grid.node(32, 0));
    assert!(upper[1] > 0.06 && lower[1] > -0.05, "{upper:?} {lower:?}");
    let file = Airfoil::read(&repository("models/sections/naca2412.dat")).unwrap();
    let Airfoil::Coordinates(points) = &file else {
        panic!("a coordinate file gives a coordinate section");
    };
    // The file's chord runs from its farthest point: its frame is the equation's turned and
    // scaled, and its leading-edge node sits at that point, not at the equation's (0, 0).
    let (le, chord, (sin, cos)) = (
        points.leading_edge(),
        points.chord(),
        points.chord_angle().sin_cos(),
    );
    let in_equation_frame = |q: [f64; 2]| {
        [
            le[0] + chord * (cos * q[0] - sin * q[1]),
            le[1] + chord * (sin * q[0] + cos * q[1]),
        ]
    };
    let from_file = ogrid::generate(&file, &params).unwrap();
    let worst = (0..128)
        .map(|i| distance_to_surface(&naca, in_equation_frame(from_file.node(i, 0))))
        .fold(0.0, f64::max);
    println!(
        "wall nodes of the file's grid off the equation's surface: {worst:.2e} chords at most"
    );
    assert!(worst < 1e-5, "{worst:e}");
}

/// Each bad coordinate file is refused by `check` and by `run` with exit status 2 and one line
/// naming the file and the line where the problem shows, and the run writes nothing.
#[test]
fn bad_coordinate_files_are_refused_naming_the_file_and_the_line() {
    let good = std::fs::read_to_string(repository("models/sections/naca0012.dat")).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let body = |range: std::ops::Range<usize>| lines[range].join("\n");
    let swapped = {
        let mut l = lines.clone();
        l.swap(10, 11);
        l.join("\n")
    };
    let repeated = {
        let mut l = lines.clone();
        l.insert(20, lines[20]);
        l.join("\n")
    };
    let crossing: String = std::iter::once(lines[0].to_owned())
        .chain(lines[1..].iter().enumerate().map(|(i, line)| {
            let mut v = line.split_whitespace().map(|x| x.parse::<f64>().unwrap());
            let (x, y) = (v.next().unwrap(), v.next().unwrap());
            // The upper surface pushed below the lower one over the front half.
            let y = if i < 64 && x < 0.5 { -2.0 * y } else { y };
            format!("{x:.8} {y:.8}")
        }))
        .collect::<Vec<_>>()
        .join("\n");
    let flat: String = std::iter::once(lines[0].to_owned())
        .chain(
            lines[1..]
                .iter()
                .map(|line| format!("{} 0.0", line.split_whitespace().next().unwrap())),
        )
        .collect::<Vec<_>>()
        .join("\n");
    let with_nan = {
        let mut l = lines.clone();
        l[12] = "0.99 nan";
        l.join("\n")
    };
    let cases: [(&str, String, &str); 8] = [
        ("empty", String::new(), "line 1"),
        ("name_only", lines[0].to_owned(), "line 2"),
        ("upper_only", body(0..66), "one surface only"),
        ("nan", with_nan, "line 13"),
        ("non_monotone", swapped, "line 12"),
        ("repeated", repeated, "line 22"),
        ("crossing", crossing, "cross"),
        ("flat", flat, "zero thickness"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, text, needle) in cases {
        let path = dir.path().join(format!("{name}.dat"));
        std::fs::write(&path, text).unwrap();
        let set = [
            "geometry.section=file".to_owned(),
            format!("geometry.coordinates={}", path.display()),
        ];
        let check = aerosens(&[
            "check",
            &scenario("naca0012_steady.toml"),
            "--set",
            &set[0],
            "--set",
            &set[1],
        ]);
        let file_name = format!("{name}.dat");
        assert_bad_input(&check, &[&file_name, needle]);
        let out = dir.path().join(format!("out_{name}"));
        assert_bad_input(
            &run(&scenario("naca0012_steady.toml"), &out, &set),
            &[&file_name, needle],
        );
        assert!(!out.exists(), "{name}: the run wrote {}", out.display());
    }
}

/// A model built from a run of a section from a coordinate file names the file and the name
/// line in its provenance, with the digest of the file's bytes; one of a NACA section names
/// the designation.
#[test]
fn a_model_file_names_its_section_and_the_digest_of_its_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    let coordinates = dir.path().join("my_section.dat");
    std::fs::copy(repository("models/sections/naca2412.dat"), &coordinates).unwrap();
    let cases = [
        (
            "file",
            vec![
                "geometry.section=file".to_owned(),
                format!("geometry.coordinates={}", coordinates.display()),
            ],
        ),
        ("naca", vec!["geometry.section=naca23012".to_owned()]),
    ];
    for (name, set) in cases {
        let out = dir.path().join(name);
        let overrides = COARSE_GRID
            .iter()
            .map(|s| s.to_string())
            .chain(["sensitivities.enabled=true".to_owned()])
            .chain(set);
        assert_success(&run(&scenario("naca0012_steady.toml"), &out, overrides));
        let model = dir.path().join(format!("{name}.toml"));
        assert_success(&aerosens(&[
            "model",
            "build",
            out.to_str().unwrap(),
            "--out",
            model.to_str().unwrap(),
        ]));
        let provenance = ModelFile::load(&model).unwrap().provenance;
        let section = provenance.section.expect("the section is recorded");
        if name == "file" {
            assert!(section.contains("my_section.dat"), "{section}");
            assert!(section.contains("NACA 2412"), "{section}");
            let bytes = std::fs::read(&coordinates).unwrap();
            assert_eq!(provenance.section_digest, Some(content_digest(&bytes)));
        } else {
            assert!(section.starts_with("NACA 23012"), "{section}");
            assert_eq!(provenance.section_digest, None);
        }
    }
}
