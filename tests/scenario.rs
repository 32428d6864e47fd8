//! The scenario layer through its public API: the embedded default and the shipped scenario
//! files are valid, defaults are those documented, overrides take effect and are checked like
//! the file, and every error names its origin and field. The unsteady tables `[motion]` and
//! `[time]`: the motion's kind decides which keys are allowed, `[time]` is resolved against it.

use std::path::{Path, PathBuf};

use aerosens::database::Sweep;
use aerosens::scenario::{
    EMBEDDED_DEFAULT_ORIGIN, EMBEDDED_DEFAULT_TOML, Flux, GridConfig, HarmonicMotion,
    HistoryMotion, Location, MotionConfig, OGridSettings, RampMotion, Reconstruction, Scenario,
    ScenarioErrorKind, SectionChoice, SquareGridSettings, TimeConfig, TimeScheme, TimeSpan,
    TrailingEdge,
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

/// The embedded default is the reference forced pitching on a coarse grid, with the whole
/// verification on.
#[test]
fn embedded_default_is_the_coarse_reference_case() {
    let scenario = Scenario::embedded_default();
    assert_eq!(scenario.case.name, "paper_k0814_coarse");
    assert_eq!(scenario.flow.mach, 0.5);
    assert_eq!(scenario.geometry.pivot, [0.25, 0.0]);
    assert_eq!(scenario.geometry.section.to_string(), "NACA 0012");
    let GridConfig::Generate(grid) = scenario.grid else {
        panic!("the default grid is generated");
    };
    assert_eq!((grid.ni, grid.nj), (64, 24));
    let unsteady = scenario.unsteady.expect("an unsteady run");
    assert_eq!(
        unsteady.motion,
        MotionConfig::Pitch(HarmonicMotion {
            alpha0_deg: 5.0,
            alpha1_deg: 0.2,
            k: 0.0814,
        })
    );
    assert!(scenario.sensitivities.enabled);
    assert!(scenario.sensitivities.plunge_cross_check);
}

/// The steady reference scenario states every default of the tables it has.
#[test]
fn steady_reference_states_every_default() {
    let minimal = parse(MINIMAL).expect("valid");
    let steady = steady_reference();
    assert_eq!(steady.case.name, "naca0012_steady");
    assert_eq!(steady.flow.alpha_deg, 1.25);
    assert_eq!(steady.geometry, minimal.geometry);
    assert_eq!(steady.grid, minimal.grid);
    assert_eq!(steady.solver, minimal.solver);
    assert_eq!(steady.output, minimal.output);
    assert_eq!(steady.flow.gamma, minimal.flow.gamma);
}

/// `scenarios/naca0012_steady.toml`, the steady reference case.
fn steady_reference() -> Scenario {
    Scenario::from_file(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/naca0012_steady.toml"),
    )
    .expect("valid")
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
        (10.0, 5000.0, 3.0)
    );
    assert_eq!(solver.coarse_levels, 2);
    assert_eq!(solver.max_iterations, 5000);
    assert_eq!(solver.residual_drop_orders, 10.0);
    assert!(scenario.output.vtk && scenario.output.plots);
    assert_eq!(scenario.unsteady, None, "no [motion]: a steady run");
}

#[test]
fn every_shipped_scenario_validates() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(&folder).expect("scenarios/ exists") {
        let path = entry.expect("readable entry").path();
        if path.extension().is_some_and(|ext| ext == "toml") {
            // A sweep file (a `[sweep]` table) validates every point's scenario.
            let text = std::fs::read_to_string(&path).unwrap();
            let table: toml::Table = text.parse().unwrap();
            let result = match table.contains_key("sweep") {
                true => Sweep::from_file(&path)
                    .map(|_| ())
                    .map_err(|e| e.to_string()),
                false => Scenario::from_file(&path)
                    .map(|_| ())
                    .map_err(|e| e.to_string()),
            };
            if let Err(error) = result {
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
        "scenarios/x.toml:4:1: flow.mach = 1.5: the Mach number must lie in [0.1, 1): the scheme \
         has no low-Mach preconditioning, and below M = 0.1 its numerical dissipation swamps \
         the flow"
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
    assert!(line.contains("`hll`, `hllc`, `hllem`"), "{line}");
}

#[test]
fn naca_four_and_five_digit_sections_and_coordinate_files_are_accepted() {
    for (name, shown) in [
        ("naca0012", Some("NACA 0012")),
        ("NACA0009", Some("NACA 0009")),
        ("naca2412", Some("NACA 2412")),
        ("naca23012", Some("NACA 23012")),
        ("naca0000", None),
    ] {
        let text = format!("{MINIMAL}[geometry]\nsection = \"{name}\"\n");
        let parsed = parse(&text).map(|s| s.geometry.section.to_string());
        assert_eq!(parsed.ok().as_deref(), shown, "{name}");
    }
    for name in ["naca2012", "naca012", "naca00123", "naca23112", "clarky"] {
        let line = error_line(&format!("{MINIMAL}[geometry]\nsection = \"{name}\"\n"), &[]);
        assert!(line.contains("geometry.section"), "{line}");
    }
    let file = "[geometry]\nsection = \"file\"\ncoordinates = \"s.dat\"\n";
    let parsed = parse(&format!("{MINIMAL}{file}")).expect("a section from a file");
    assert_eq!(parsed.geometry.section, SectionChoice::File);
    for (table, key) in [
        ("[geometry]\nsection = \"file\"\n", "geometry.coordinates"),
        (
            "[geometry]\ncoordinates = \"s.dat\"\n",
            "geometry.coordinates",
        ),
        (
            "[geometry]\nsection = \"file\"\ncoordinates = \"s.dat\"\ntrailing_edge = \"closed\"\n",
            "geometry.trailing_edge",
        ),
        (
            "[geometry]\nsection = \"file\"\ncoordinates = \"\"\n",
            "geometry.coordinates",
        ),
    ] {
        let line = error_line(&format!("{MINIMAL}{table}"), &[]);
        assert!(line.contains(key), "{table}: {line}");
    }
}

#[test]
fn ni_must_be_even() {
    let line = error_line(MINIMAL, &["grid.ni=101"]);
    assert!(line.contains("grid.ni = 101"), "{line}");
}

/// `grid.family = "square"` takes `n` and its own far-field default, also switched on from the
/// command line over the steady reference scenario.
#[test]
fn square_family_takes_n_and_its_far_field_default() {
    let square = Scenario::from_toml_str_with_overrides(
        MINIMAL,
        "test.toml",
        &["grid.family=square", "grid.n=128"],
    )
    .expect("valid");
    assert_eq!(
        square.grid,
        GridConfig::Square(SquareGridSettings {
            n: 128,
            far_field_radius: 150.0,
        })
    );
    let reference = Scenario::from_file_with_overrides(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/naca0012_steady.toml"),
        &[
            "grid.family=square",
            "grid.n=64",
            "grid.far_field_radius=40",
        ],
    )
    .expect("valid");
    assert_eq!(
        reference.grid,
        GridConfig::Square(SquareGridSettings {
            n: 64,
            far_field_radius: 40.0,
        })
    );
    let o_grid = Scenario::from_toml_str_with_overrides(
        MINIMAL,
        "test.toml",
        &["grid.family=o-grid", "grid.ni=64"],
    )
    .expect("valid");
    assert!(matches!(o_grid.grid, GridConfig::Generate(grid) if grid.ni == 64));
}

/// A key of the other family, or a square grid's odd `n`, is an error naming the key.
#[test]
fn keys_of_the_other_grid_family_are_named() {
    for (overrides, key) in [
        (&["grid.family=square", "grid.ni=64"][..], "`ni`"),
        (
            &["grid.family=square", "grid.wall_spacing=0.001"][..],
            "`wall_spacing`",
        ),
        (&["grid.n=64"][..], "`n`"),
        (&["grid.family=o-grid", "grid.n=64"][..], "`n`"),
        (&["grid.family=square", "grid.n=101"][..], "grid.n = 101"),
        (&["grid.family=square", "grid.n=4096"][..], "grid.n = 4096"),
        (&["grid.family=squares"][..], "square"),
    ] {
        let line = error_line(MINIMAL, overrides);
        assert!(line.contains(key), "{overrides:?}: {line}");
    }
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
    let summary = steady_reference().to_string();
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

const PITCH: &str = "[motion]\nkind = \"pitch\"\nalpha0_deg = 5.0\nalpha1_deg = 0.2\nk = 0.0814\n";
const RAMP: &str =
    "[motion]\nkind = \"ramp\"\nalpha_start_deg = 0.0\nalpha_end_deg = 1.0\nduration = 10.0\n";
const HISTORY: &str = "[motion]\nkind = \"history\"\nfile = \"history.csv\"\n";

/// `MINIMAL` followed by `tables`.
fn with(tables: &str) -> String {
    format!("{MINIMAL}{tables}")
}

/// The time-stepping defaults with the given span.
fn default_time(span: TimeSpan) -> TimeConfig {
    TimeConfig {
        scheme: TimeScheme::Bdf2,
        span,
        inner_iterations: 30,
        inner_drop_orders: 3.0,
        checkpoint_every: 50,
        vtk_every: 0,
    }
}

#[test]
fn paper_scenarios_are_the_reference_case() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    for (file, k) in [("paper_k0814.toml", 0.0814), ("paper_k0407.toml", 0.0407)] {
        let scenario = Scenario::from_file(folder.join(file)).expect("valid");
        assert_eq!(scenario.flow.mach, 0.5, "{file}");
        assert_eq!(scenario.geometry.pivot, [0.25, 0.0], "{file}");
        assert_eq!(scenario.geometry.section.to_string(), "NACA 0012", "{file}");
        assert!(
            matches!(scenario.grid, GridConfig::Generate(grid) if (grid.ni, grid.nj) == (300, 100)),
            "{file}"
        );
        let unsteady = scenario.unsteady.expect("an unsteady run");
        assert_eq!(
            unsteady.motion,
            MotionConfig::Pitch(HarmonicMotion {
                alpha0_deg: 5.0,
                alpha1_deg: 0.2,
                k,
            }),
            "{file}"
        );
        assert_eq!(
            unsteady.time,
            default_time(TimeSpan::Periodic {
                periods: 3.0,
                steps_per_period: 128,
            }),
            "{file}"
        );
        // omega = 2 V k / c, T = 2 pi / omega, dt = T / 128.
        let dt = unsteady.time_step(0.5).expect("periodic");
        let expected = 2.0 * std::f64::consts::PI / (2.0 * 0.5 * k) / 128.0;
        assert!((dt - expected).abs() < 1e-14 * expected, "{file}: {dt}");
        assert!(
            scenario.sensitivities.enabled && scenario.sensitivities.plunge_cross_check,
            "{file}"
        );
    }
}

#[test]
fn motion_without_time_takes_the_time_defaults() {
    let pitch = parse(&with(PITCH))
        .expect("valid")
        .unsteady
        .expect("unsteady");
    assert_eq!(
        pitch.time,
        default_time(TimeSpan::Periodic {
            periods: 3.0,
            steps_per_period: 128,
        })
    );

    let ramp = parse(&with(RAMP))
        .expect("valid")
        .unsteady
        .expect("unsteady");
    assert_eq!(
        ramp.motion,
        MotionConfig::Ramp(RampMotion {
            alpha_start_deg: 0.0,
            alpha_end_deg: 1.0,
            duration: 10.0,
            pitching: true,
        })
    );
    assert_eq!(
        ramp.time,
        default_time(TimeSpan::Stepped {
            dt: 0.1,
            duration: Some(60.0),
        }),
        "a ramp runs 50 time units past its end by default"
    );

    let history = parse(&with(HISTORY))
        .expect("valid")
        .unsteady
        .expect("unsteady");
    assert_eq!(
        history.time.span,
        TimeSpan::Stepped {
            dt: 0.1,
            duration: None,
        },
        "a history runs to its last time by default"
    );
}

#[test]
fn time_keys_of_the_motion_kind_are_used() {
    let text = with(&format!(
        "{RAMP}pitching = false\n[time]\nscheme = \"ssprk3\"\ndt = 0.01\nduration = 25\n\
         checkpoint_every = 0\nvtk_every = 10\n"
    ));
    let unsteady = parse(&text).expect("valid").unsteady.expect("unsteady");
    assert!(matches!(
        unsteady.motion,
        MotionConfig::Ramp(RampMotion {
            pitching: false,
            ..
        })
    ));
    assert_eq!(unsteady.time.scheme, TimeScheme::Ssprk3);
    assert_eq!(
        unsteady.time.span,
        TimeSpan::Stepped {
            dt: 0.01,
            duration: Some(25.0),
        }
    );
    assert_eq!(
        (unsteady.time.checkpoint_every, unsteady.time.vtk_every),
        (0, 10)
    );

    let plunge = Scenario::from_toml_str_with_overrides(
        &with(PITCH),
        "test.toml",
        &[
            "motion.kind=plunge",
            "motion.alpha1_deg=0",
            "time.periods=1.5",
            "time.steps_per_period=4",
            "time.inner_iterations=5",
            "time.inner_drop_orders=2",
        ],
    )
    .expect("valid overrides")
    .unsteady
    .expect("unsteady");
    assert!(matches!(plunge.motion, MotionConfig::Plunge(h) if h.alpha1_deg == 0.0));
    assert_eq!(
        plunge.time.span,
        TimeSpan::Periodic {
            periods: 1.5,
            steps_per_period: 4,
        }
    );
    assert_eq!(
        (plunge.time.inner_iterations, plunge.time.inner_drop_orders),
        (5, 2.0)
    );
}

#[test]
fn time_without_motion_is_rejected() {
    let line = error_line(&with("[time]\nperiods = 3\n"), &[]);
    assert_eq!(
        line,
        "test.toml:6:2: time: the [time] table sets up an unsteady run and needs a [motion] \
         table; a scenario without [motion] is steady"
    );
}

#[test]
fn fields_of_another_motion_kind_are_rejected() {
    let line = error_line(&with(&format!("{RAMP}k = 0.1\n")), &[]);
    assert_eq!(
        line,
        "test.toml:11:1: motion.k: not a field of kind = \"ramp\", which has alpha_start_deg, \
         alpha_end_deg, duration, pitching"
    );
    let line = error_line(&with(PITCH), &["motion.duration=10"]);
    assert_eq!(
        line,
        "test.toml (--set): motion.duration: not a field of kind = \"pitch\", which has \
         alpha0_deg, alpha1_deg, k"
    );
    let line = error_line(&with(HISTORY), &["motion.kind=pitch"]);
    assert!(
        line.starts_with("test.toml:8:1: motion.file: not a field of kind = \"pitch\""),
        "{line}"
    );
}

#[test]
fn motion_kind_must_be_given_and_known() {
    let line = error_line(&with("[motion]\nk = 0.1\n"), &[]);
    assert_eq!(line, "test.toml:6:2: missing field motion.kind");
    let line = error_line(&with(PITCH), &["motion.kind=spin"]);
    assert_eq!(
        line,
        "test.toml (--set): motion.kind: unknown variant `spin`, expected one of `pitch`, \
         `plunge`, `ramp`, `history`"
    );
    let line = error_line(&with(PITCH), &["motion.kind=3"]);
    assert!(line.contains("motion.kind: expected a string"), "{line}");
}

#[test]
fn missing_motion_field_names_its_path() {
    let line = error_line(&with(&PITCH.replace("k = 0.0814\n", "")), &[]);
    assert_eq!(line, "test.toml:6:2: missing field motion.k");
}

#[test]
fn time_keys_that_do_not_fit_the_motion_are_rejected() {
    for (tables, key, reason) in [
        (PITCH, "dt = 0.1", "applies to non-periodic motions"),
        (PITCH, "duration = 50", "applies to non-periodic motions"),
        (RAMP, "periods = 3", "applies to periodic motions"),
        (
            HISTORY,
            "steps_per_period = 64",
            "applies to periodic motions",
        ),
    ] {
        let name = key.split(' ').next().expect("a key");
        let line = error_line(&with(&format!("{tables}[time]\n{key}\n")), &[]);
        assert!(line.contains(&format!(": time.{name}: {reason}")), "{line}");
        assert!(line.starts_with("test.toml:"), "{line}");
    }
    let line = error_line(&with(PITCH), &["time.dt=0.1"]);
    assert_eq!(
        line,
        "test.toml (--set): time.dt: applies to non-periodic motions (ramp, history); a pitch \
         motion runs for `time.periods` periods of `time.steps_per_period` steps"
    );
}

#[test]
fn inner_iterations_belong_to_the_implicit_scheme() {
    let line = error_line(
        &with(PITCH),
        &["time.scheme=ssprk3", "time.inner_iterations=10"],
    );
    assert!(
        line.contains("time.inner_iterations: applies to the implicit scheme \"bdf2\" only"),
        "{line}"
    );
    let line = error_line(&with(PITCH), &["time.scheme=euler"]);
    assert!(line.contains("time.scheme"), "{line}");
    assert!(line.contains("`bdf2` or `ssprk3`"), "{line}");
}

#[test]
fn unknown_time_key_lists_the_keys() {
    let line = error_line(&with(PITCH), &["time.step=0.1"]);
    assert!(line.contains("unknown field `step` in [time]"), "{line}");
    assert!(line.contains("steps_per_period, dt, duration"), "{line}");
}

#[test]
fn unsteady_values_out_of_range_name_field_and_range() {
    for (tables, overrides, expected) in [
        (
            PITCH,
            &["motion.k=0"][..],
            "motion.k = 0: the reduced frequency",
        ),
        (
            PITCH,
            &["motion.k=nan"],
            "motion.k = nan: not a finite number",
        ),
        (
            PITCH,
            &["motion.alpha0_deg=-inf"],
            "motion.alpha0_deg = -inf",
        ),
        (PITCH, &["motion.alpha0_deg=30"], "motion.alpha0_deg = 30"),
        (
            PITCH,
            &["motion.alpha1_deg=25.5"],
            "motion.alpha1_deg = 25.5: the angle of attack alpha0 +- alpha1",
        ),
        (PITCH, &["time.periods=0"], "time.periods = 0"),
        (PITCH, &["time.periods=inf"], "time.periods = inf"),
        (
            PITCH,
            &["time.steps_per_period=3"],
            "time.steps_per_period = 3: ",
        ),
        (
            PITCH,
            &["time.inner_iterations=0"],
            "time.inner_iterations = 0",
        ),
        (
            PITCH,
            &["time.inner_drop_orders=0"],
            "time.inner_drop_orders = 0",
        ),
        (
            RAMP,
            &["motion.duration=0"],
            "motion.duration = 0: the ramp duration",
        ),
        (
            RAMP,
            &["motion.alpha_end_deg=-31"],
            "motion.alpha_end_deg = -31",
        ),
        (
            RAMP,
            &["motion.alpha_start_deg=nan"],
            "motion.alpha_start_deg = nan",
        ),
        (
            RAMP,
            &["time.dt=-0.1"],
            "time.dt = -0.1: the time step must be > 0",
        ),
        (
            RAMP,
            &["time.duration=inf"],
            "time.duration = inf: not a finite number",
        ),
        (HISTORY, &["motion.file="], "motion.file = \"\": "),
        (HISTORY, &["time.duration=0"], "time.duration = 0"),
    ] {
        let line = error_line(&with(tables), overrides);
        assert!(line.contains(expected), "{overrides:?}: {line}");
        assert!(line.starts_with("test.toml (--set): "), "{line}");
    }
    let line = error_line(&with(&PITCH.replace("0.0814", "-0.1")), &[]);
    assert!(
        line.starts_with("test.toml:10:1: motion.k = -0.1"),
        "{line}"
    );
    let line = error_line(&with(&PITCH.replace("0.0814", "\"fast\"")), &[]);
    assert_eq!(
        line,
        "test.toml:10:1: motion.k: invalid type: string \"fast\", expected f64"
    );
}

#[test]
fn history_file_is_resolved_against_the_scenario_folder() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("case.toml");
    std::fs::write(&path, with(HISTORY)).expect("write");
    let scenario = Scenario::from_file(&path).expect("valid");
    assert_eq!(
        scenario.unsteady.expect("unsteady").motion,
        MotionConfig::History(HistoryMotion {
            file: dir.path().join("history.csv"),
        })
    );
}

#[test]
fn summary_shows_the_motion_and_time_stepping() {
    let steady = steady_reference().to_string();
    assert!(steady.contains("steady run"), "{steady}");

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_k0814.toml");
    let summary = Scenario::from_file(path).expect("valid").to_string();
    for expected in [
        "pitch about the pivot",
        "alpha = 5 + 0.2 sin(omega t) deg, k = 0.0814",
        "period 77.1890",
        "BDF2 dual time stepping, 3 periods of 128 steps, dt = 0.603039",
        "30 inner iterations",
        "checkpoints every 50 steps, VTK snapshots never",
    ] {
        assert!(summary.contains(expected), "`{expected}` not in\n{summary}");
    }

    let ramp = parse(&with(RAMP)).expect("valid").to_string();
    assert!(
        ramp.contains("pitch ramp (q = alpha_dot): alpha from 0 to 1 deg over 10"),
        "{ramp}"
    );
    assert!(ramp.contains("up to t = 60, dt = 0.100000"), "{ramp}");
    let history = parse(&with(HISTORY)).expect("valid").to_string();
    assert!(
        history.contains("up to the history's last time"),
        "{history}"
    );
}
