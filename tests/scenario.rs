//! The scenario layer through its public API: the embedded default and the shipped scenario
//! files are valid, defaults are those documented, overrides take effect and are checked like
//! the file, and every error names its origin and field.

use std::path::{Path, PathBuf};

use aerosens::scenario::{
    EMBEDDED_DEFAULT_ORIGIN, EMBEDDED_DEFAULT_TOML, Flux, GridConfig, Location, OGridSettings,
    Reconstruction, Scenario, ScenarioErrorKind, TrailingEdge,
};

const MINIMAL: &str = "[case]\nname = \"minimal\"\n[flow]\nmach = 0.5\nalpha_deg = 1.25\n";

fn parse(text: &str) -> Result<Scenario, aerosens::scenario::ScenarioError> {
    Scenario::from_toml_str(text, "test.toml")
}

fn error_line(text: &str, overrides: &[&str]) -> String {
    Scenario::from_toml_str_with_overrides(text, "test.toml", overrides)
        .expect_err("the scenario is invalid")
        .to_string()
}

#[test]
fn embedded_default_is_the_reference_case() {
    let scenario = Scenario::embedded_default();
    assert_eq!(scenario.case.name, "naca0012_steady");
    assert_eq!(scenario.flow.mach, 0.5);
    assert_eq!(scenario.flow.alpha_deg, 1.25);
    assert_eq!(scenario.geometry.section.thickness_percent, 12);
    let GridConfig::Generate(grid) = scenario.grid else {
        panic!("the default grid is generated");
    };
    assert_eq!((grid.ni, grid.nj), (300, 100));
}

#[test]
fn embedded_default_states_every_default() {
    let minimal = parse(MINIMAL).expect("valid");
    let default = Scenario::embedded_default();
    assert_eq!(default.geometry, minimal.geometry);
    assert_eq!(default.grid, minimal.grid);
    assert_eq!(default.solver, minimal.solver);
    assert_eq!(default.output, minimal.output);
    assert_eq!(default.flow.gamma, minimal.flow.gamma);
}

#[test]
fn omitted_tables_take_the_documented_defaults() {
    let scenario = parse(MINIMAL).expect("valid");
    assert_eq!(scenario.flow.gamma, 1.4);
    assert_eq!(scenario.geometry.trailing_edge, TrailingEdge::Sharp);
    assert_eq!(scenario.geometry.pivot, [0.25, 0.0]);
    assert_eq!(
        scenario.grid,
        GridConfig::Generate(OGridSettings {
            ni: 300,
            nj: 100,
            far_field_radius: 50.0,
            wall_spacing: None,
            leading_edge_spacing: None,
            trailing_edge_spacing: None,
        })
    );
    let solver = &scenario.solver;
    assert_eq!(solver.flux, Flux::Hll);
    assert_eq!(solver.reconstruction, Reconstruction::Muscl);
    assert!(solver.vortex_correction);
    assert_eq!(
        (solver.cfl, solver.cfl_max, solver.cfl_growth),
        (10.0, 5000.0, 1.2)
    );
    assert_eq!(solver.max_iterations, 5000);
    assert_eq!(solver.residual_drop_orders, 10.0);
    assert!(scenario.output.vtk && scenario.output.plots);
}

#[test]
fn every_shipped_scenario_validates() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(&folder).expect("scenarios/ exists") {
        let path = entry.expect("readable entry").path();
        if path.extension().is_some_and(|ext| ext == "toml") {
            if let Err(error) = Scenario::from_file(&path) {
                panic!("{error}");
            }
            count += 1;
        }
    }
    assert!(count > 0, "no scenario files in {}", folder.display());
}

#[test]
fn overrides_take_effect() {
    let scenario = Scenario::from_toml_str_with_overrides(
        EMBEDDED_DEFAULT_TOML,
        EMBEDDED_DEFAULT_ORIGIN,
        &[
            "flow.mach=0.6",
            "grid.ni=128",
            "solver.flux=hllc",
            "geometry.pivot=[0.3,0.0]",
            "solver.krylov_dimension = 10",
            "case.description=a = b",
        ],
    )
    .expect("valid overrides");
    assert_eq!(scenario.flow.mach, 0.6);
    assert!(matches!(scenario.grid, GridConfig::Generate(grid) if grid.ni == 128));
    assert_eq!(scenario.solver.flux, Flux::Hllc);
    assert_eq!(scenario.solver.krylov_dimension, 10);
    assert_eq!(scenario.geometry.pivot, [0.3, 0.0]);
    assert_eq!(scenario.case.description, "a = b");
}

#[test]
fn override_can_add_an_omitted_table() {
    let scenario =
        Scenario::from_toml_str_with_overrides(MINIMAL, "test.toml", &["output.vtk=false"])
            .expect("valid override");
    assert!(!scenario.output.vtk);
}

#[test]
fn override_of_unknown_key_is_rejected_like_the_file() {
    let from_set = error_line(MINIMAL, &["flow.machh=0.5"]);
    assert_eq!(
        from_set,
        "test.toml (--set): unknown field `machh` in [flow], expected one of mach, alpha_deg, gamma"
    );
    let in_file = error_line(&format!("{MINIMAL}machh = 0.5\n"), &[]);
    assert_eq!(
        in_file,
        "test.toml:6:1: unknown field `machh` in [flow], expected one of mach, alpha_deg, gamma"
    );
}

#[test]
fn out_of_range_value_names_field_and_range() {
    let error = Scenario::from_toml_str(&MINIMAL.replace("0.5", "1.5"), "scenarios/x.toml")
        .expect_err("supersonic");
    assert_eq!(error.location, Location::Line { line: 4, column: 1 });
    assert_eq!(
        error.to_string(),
        "scenarios/x.toml:4:1: flow.mach = 1.5: the Mach number must lie in (0, 1)"
    );
}

#[test]
fn missing_required_field_names_its_path() {
    let error = parse("[case]\nname = \"x\"\n[flow]\nmach = 0.5\n").expect_err("no alpha");
    assert!(matches!(
        &error.kind,
        ScenarioErrorKind::MissingField { table, field } if table == "flow" && field == "alpha_deg"
    ));
    assert_eq!(
        error.to_string(),
        "test.toml:3:2: missing field flow.alpha_deg"
    );
}

#[test]
fn missing_required_table_is_named() {
    let error = parse("[case]\nname = \"x\"\n").expect_err("no [flow]");
    assert_eq!(error.to_string(), "test.toml: missing table [flow]");
}

#[test]
fn wrong_type_names_the_field() {
    let line = error_line(MINIMAL, &["flow.mach=fast"]);
    assert_eq!(
        line,
        "test.toml (--set): flow.mach: invalid type: string \"fast\", expected f64"
    );
}

#[test]
fn unknown_enum_variant_lists_the_choices() {
    let line = error_line(&format!("{MINIMAL}[solver]\nflux = \"roe\"\n"), &[]);
    assert!(line.contains("solver.flux"), "{line}");
    assert!(line.contains("`hll` or `hllc`"), "{line}");
}

#[test]
fn only_symmetric_four_digit_sections_are_accepted() {
    for (name, thickness) in [
        ("naca0012", Some(12)),
        ("NACA0009", Some(9)),
        ("naca0000", None),
    ] {
        let text = format!("{MINIMAL}[geometry]\nsection = \"{name}\"\n");
        let parsed = parse(&text).map(|s| s.geometry.section.thickness_percent);
        assert_eq!(parsed.ok(), thickness, "{name}");
    }
    for name in ["naca2412", "naca012", "naca00123", "clarky"] {
        let line = error_line(&format!("{MINIMAL}[geometry]\nsection = \"{name}\"\n"), &[]);
        assert!(line.contains("geometry.section"), "{line}");
    }
}

#[test]
fn ni_must_be_even() {
    let line = error_line(MINIMAL, &["grid.ni=101"]);
    assert!(line.contains("grid.ni = 101"), "{line}");
}

#[test]
fn cfl_ramp_must_not_fall() {
    let line = error_line(MINIMAL, &["solver.cfl=100", "solver.cfl_max=50"]);
    assert!(line.contains("solver.cfl_max = 50"), "{line}");
    assert!(line.starts_with("test.toml (--set)"), "{line}");
}

#[test]
fn case_name_must_be_a_folder_name() {
    for name in ["", "..", "a/b"] {
        let line = error_line(&MINIMAL.replace("minimal", name), &[]);
        assert!(line.contains("case.name"), "{line}");
    }
}

#[test]
fn setting_below_a_value_is_rejected() {
    let line = error_line(MINIMAL, &["flow.mach.x=1"]);
    assert!(line.contains("flow.mach: is not a table"), "{line}");
}

#[test]
fn syntax_error_carries_line_and_column() {
    let error = parse("[case]\nname = \"x\"\n[flow]\nmach = = 0.5\n").expect_err("bad TOML");
    assert!(matches!(error.kind, ScenarioErrorKind::Syntax(_)));
    assert_eq!(error.location, Location::Line { line: 4, column: 8 });
    assert!(!error.to_string().contains('\n'));
}

#[test]
fn grid_file_is_resolved_against_the_scenario_folder() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("case.toml");
    std::fs::write(&path, format!("{MINIMAL}[grid]\nfile = \"grids/o.p3d\"\n")).expect("write");
    let scenario = Scenario::from_file(&path).expect("valid");
    assert_eq!(
        scenario.grid,
        GridConfig::File(dir.path().join("grids/o.p3d"))
    );

    let absolute =
        Scenario::from_file_with_overrides(&path, &["grid.file=/data/o.p3d"]).expect("valid");
    assert_eq!(
        absolute.grid,
        GridConfig::File(PathBuf::from("/data/o.p3d"))
    );
}

#[test]
fn summary_shows_the_setup() {
    let summary = Scenario::embedded_default().to_string();
    for expected in [
        "naca0012_steady",
        "M = 0.5",
        "alpha = 1.25 deg",
        "NACA 0012",
        "300 x 100 = 30000 cells",
        "HLL flux",
        "MUSCL",
    ] {
        assert!(summary.contains(expected), "`{expected}` not in\n{summary}");
    }
}
