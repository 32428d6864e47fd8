//! The output layer writes files that other programs read: PNG charts that decode to the panel
//! layout asked for, and VTK structured grids that read back with the same nodes and fields.

use std::f64::consts::PI;

use aerosens::geometry::Grid;
use aerosens::output::OutputError;
use aerosens::output::plots::{Chart, PANEL_HEIGHT, PANEL_WIDTH, Series, SeriesStyle, save_png};
use aerosens::output::vtk::write_structured_grid;
use vtkio::model::{DataSet, Extent, Piece, Vtk};

/// A Cp-like distribution on both surfaces, inverted y as aerodynamicists plot it.
fn cp_chart() -> Chart {
    let x: Vec<f64> = (0..=60)
        .map(|k| 0.5 * (1.0 - (PI * k as f64 / 60.0).cos()))
        .collect();
    let upper = x
        .iter()
        .map(|&x| (x, 1.0 - 2.4 * (1.0 - x).powi(2) * x.sqrt() * 2.0))
        .collect();
    let lower = x
        .iter()
        .map(|&x| (x, 1.0 - 1.2 * (1.0 - x) * x.sqrt()))
        .collect();
    Chart {
        title: "Surface pressure, NACA 0012, M = 0.5, alpha = 2 deg".into(),
        x_label: "x/c".into(),
        y_label: "Cp".into(),
        series: vec![
            Series::new("upper", upper, SeriesStyle::Line),
            Series::new("lower", lower, SeriesStyle::LineMarkers),
        ],
        invert_y: true,
        ..Chart::default()
    }
}

/// A residual history over eight decades on a log axis.
fn residual_chart() -> Chart {
    let density = (0..400)
        .map(|n| {
            (
                n as f64,
                1e-1 * (-(n as f64) / 22.0).exp() * (1.0 + 0.3 * (n as f64 / 5.0).sin()),
            )
        })
        .collect();
    let energy = (0..400)
        .step_by(10)
        .map(|n| (n as f64, 3e-1 * (-(n as f64) / 25.0).exp()))
        .collect();
    Chart {
        title: "Convergence".into(),
        x_label: "iteration".into(),
        y_label: "residual L2 norm".into(),
        series: vec![
            Series::new("density", density, SeriesStyle::Line),
            Series::new("energy", energy, SeriesStyle::Markers),
        ],
        log_y: true,
        ..Chart::default()
    }
}

/// The RGB pixels of the PNG at `path`.
fn decode(path: &std::path::Path) -> image::RgbImage {
    image::open(path).expect("the PNG decodes").to_rgb8()
}

#[test]
fn panels_png_has_the_layout_size_and_is_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("panels.png");
    let charts = [cp_chart(), residual_chart(), cp_chart()];
    save_png(&path, &charts, 2).unwrap();

    let img = decode(&path);
    assert_eq!(img.dimensions(), (2 * PANEL_WIDTH, 2 * PANEL_HEIGHT));
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 50, "only {} colours", colours.len());
    // Each drawn panel shows the first series colour (Tableau blue) and dark text in its
    // title band; the fourth cell of the 2 x 2 layout stays white.
    let panel_has = |col: u32, row: u32, y_end: u32, pred: &dyn Fn([u8; 3]) -> bool| {
        (row * PANEL_HEIGHT..row * PANEL_HEIGHT + y_end).any(|y| {
            (col * PANEL_WIDTH..(col + 1) * PANEL_WIDTH).any(|x| pred(img.get_pixel(x, y).0))
        })
    };
    let blue = |p: [u8; 3]| p == [31, 119, 180];
    let dark = |p: [u8; 3]| p.iter().all(|&c| c < 80);
    for (col, row) in [(0, 0), (1, 0), (0, 1)] {
        assert!(
            panel_has(col, row, PANEL_HEIGHT, &blue),
            "panel ({col}, {row}) has no curve"
        );
        assert!(
            panel_has(col, row, 40, &dark),
            "panel ({col}, {row}) has no title"
        );
    }
    assert!(!panel_has(1, 1, PANEL_HEIGHT, &|p| p != [255, 255, 255]));
}

#[test]
fn awkward_data_draws_without_panicking() {
    let dir = tempfile::tempdir().unwrap();
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let awkward = vec![
        Series::new("empty", vec![], SeriesStyle::Line),
        Series::new(
            "all invalid",
            vec![(nan, 1.0), (1.0, inf), (-inf, nan)],
            SeriesStyle::LineMarkers,
        ),
        Series::new(
            "gaps",
            vec![(0.0, 1.0), (1.0, nan), (2.0, -3.0), (3.0, 0.0)],
            SeriesStyle::Line,
        ),
        Series::new(
            "huge",
            vec![(1e300, -1e300), (4.0, 1e99)],
            SeriesStyle::Markers,
        ),
        Series::new(
            "extremes",
            vec![(-1e100, 1e-100), (1e100, 1e100)],
            SeriesStyle::Line,
        ),
    ];
    let constant = vec![Series::new(
        "constant",
        vec![(2.0, 5.0); 4],
        SeriesStyle::Line,
    )];
    let single = vec![Series::new(
        "one point",
        vec![(0.0, 0.0)],
        SeriesStyle::Markers,
    )];
    let many = (0..25)
        .map(|k| {
            Series::new(
                format!("s{k}"),
                vec![(0.0, k as f64), (1.0, 2.0 * k as f64)],
                SeriesStyle::Line,
            )
        })
        .collect();
    let mut charts = Vec::new();
    for series in [awkward, constant, single, many, vec![]] {
        for (log_y, invert_y) in [(false, false), (true, false), (false, true), (true, true)] {
            charts.push(Chart {
                title: String::new(),
                series: series.clone(),
                log_y,
                invert_y,
                ..Chart::default()
            });
        }
    }
    for (k, chart) in charts.iter().enumerate() {
        let path = dir.path().join(format!("awkward-{k}.png"));
        save_png(&path, std::slice::from_ref(chart), 0).unwrap();
        assert_eq!(decode(&path).dimensions(), (PANEL_WIDTH, PANEL_HEIGHT));
    }
}

#[test]
fn png_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-dir").join("plot.png");
    let err = save_png(&missing, &[cp_chart()], 1).unwrap_err();
    assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("plot.png"), "{err}");

    let empty = dir.path().join("empty.png");
    let err = save_png(&empty, &[], 1).unwrap_err();
    assert!(matches!(err, OutputError::Plot { .. }), "{err:?}");
    assert!(err.to_string().contains("empty.png"), "{err}");
    assert!(!empty.exists());

    let err = save_png(&dir.path().join("plot.jpg"), &[cp_chart()], 1).unwrap_err();
    assert!(matches!(err, OutputError::Plot { .. }), "{err:?}");
}

/// An annulus O-grid, `i` running clockwise as the Grid orientation requires.
fn annulus(ni: usize, nj: usize) -> Grid {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for j in 0..=nj {
        let r = 1.0 + 0.5 * j as f64;
        for i in 0..ni {
            let t = -2.0 * PI * i as f64 / ni as f64;
            x.push(r * t.cos());
            y.push(r * t.sin());
        }
    }
    Grid { ni, nj, x, y }
}

#[test]
fn vts_reads_back_with_the_same_nodes_and_fields() {
    let (ni, nj) = (12, 3);
    let grid = annulus(ni, nj);
    let pressure: Vec<f64> = (0..ni * nj).map(|c| 1.0 + 0.01 * c as f64).collect();
    let mach: Vec<f64> = (0..ni * nj).map(|c| (c as f64).sin()).collect();
    let velocity: Vec<[f64; 2]> = (0..ni * nj).map(|c| [c as f64, -0.5 * c as f64]).collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flow.vts");
    write_structured_grid(
        &path,
        &grid,
        &[("p", &pressure), ("Mach", &mach)],
        &[("velocity", &velocity)],
    )
    .unwrap();

    let vtk = Vtk::import(&path).unwrap();
    let DataSet::StructuredGrid {
        extent, mut pieces, ..
    } = vtk.data
    else {
        panic!("not a structured grid");
    };
    let expected_extent = Extent::Ranges([0..=ni as i32, 0..=nj as i32, 0..=0]);
    assert_eq!(extent, expected_extent);
    assert_eq!(pieces.len(), 1);
    let Piece::Inline(piece) = pieces.remove(0) else {
        panic!("the piece is not inline");
    };
    let points: Vec<f64> = piece.points.into_vec().expect("f64 points");
    assert_eq!(points.len(), 3 * (ni + 1) * (nj + 1));
    for j in 0..=nj {
        for i in 0..=ni {
            let k = 3 * (j * (ni + 1) + i);
            let [x, y] = grid.node(i, j);
            assert_eq!(points[k..k + 3], [x, y, 0.0], "node ({i}, {j})");
        }
    }

    // vtkio 0.6.3 counts the cells of an extent as (nx-1)(ny-1)(nz-1), zero for a flat grid,
    // and so drops every cell array on reading; decode them from the file instead.
    let xml = std::fs::read_to_string(&path).unwrap();
    assert_eq!(cell_array(&xml, "p"), (1, pressure));
    assert_eq!(cell_array(&xml, "Mach"), (1, mach));
    let expected: Vec<f64> = velocity.iter().flat_map(|&[u, v]| [u, v, 0.0]).collect();
    assert_eq!(cell_array(&xml, "velocity"), (3, expected));
}

/// Number of components and values of the inline binary `Float64` cell array `name` of a
/// `.vts` file: base64 of a `UInt64` byte count followed by the little-endian values.
fn cell_array(xml: &str, name: &str) -> (usize, Vec<f64>) {
    let cell_data = &xml[xml.find("<CellData").unwrap()..xml.find("</CellData>").unwrap()];
    let open = cell_data
        .find(&format!("Name=\"{name}\""))
        .unwrap_or_else(|| panic!("no cell array {name}"));
    let tag_start = cell_data[..open].rfind("<DataArray").unwrap();
    let tag = &cell_data[tag_start..];
    let (attributes, rest) = tag.split_once('>').unwrap();
    assert!(attributes.contains("type=\"Float64\"") && attributes.contains("format=\"binary\""));
    let components = attributes
        .split_once("NumberOfComponents=\"")
        .and_then(|(_, r)| r.split_once('"'))
        .map_or(1, |(n, _)| n.parse().unwrap());
    let bytes = base64::decode(rest.split_once('<').unwrap().0.trim()).unwrap();
    let (header, data) = bytes.split_at(8);
    assert_eq!(
        u64::from_le_bytes(header.try_into().unwrap()) as usize,
        data.len()
    );
    let values = data
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    (components, values)
}

#[test]
fn wrong_field_length_is_an_error_naming_field_and_file() {
    let grid = annulus(8, 2);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.vts");
    let short = vec![0.0; 15];
    let err = write_structured_grid(&path, &grid, &[("p", &short)], &[]).unwrap_err();
    let OutputError::FieldLength {
        field,
        len,
        expected,
        ..
    } = &err
    else {
        panic!("expected FieldLength, got {err:?}");
    };
    assert_eq!((field.as_str(), *len, *expected), ("p", 15, 16));
    assert!(err.to_string().contains("bad.vts"), "{err}");
    assert!(!path.exists());

    let long = vec![[0.0; 2]; 17];
    let err = write_structured_grid(&path, &grid, &[], &[("velocity", &long)]).unwrap_err();
    assert!(
        matches!(err, OutputError::FieldLength { len: 17, .. }),
        "{err:?}"
    );
}

#[test]
fn malformed_grids_and_names_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("grid.vts");
    let mut grid = annulus(8, 2);
    grid.x.pop();
    let err = write_structured_grid(&path, &grid, &[], &[]).unwrap_err();
    assert!(matches!(err, OutputError::Vtk { .. }), "{err:?}");

    let empty = Grid {
        ni: 0,
        nj: 0,
        x: vec![],
        y: vec![],
    };
    let err = write_structured_grid(&path, &empty, &[], &[]).unwrap_err();
    assert!(matches!(err, OutputError::Vtk { .. }), "{err:?}");

    let grid = annulus(8, 2);
    let err = write_structured_grid(&dir.path().join("grid.vtk"), &grid, &[], &[]).unwrap_err();
    assert!(matches!(err, OutputError::Vtk { .. }), "{err:?}");
    let p = vec![0.0; 16];
    let err = write_structured_grid(&path, &grid, &[("p", &p), ("p", &p)], &[]).unwrap_err();
    assert!(matches!(err, OutputError::Vtk { .. }), "{err:?}");

    let err =
        write_structured_grid(&dir.path().join("missing/grid.vts"), &grid, &[], &[]).unwrap_err();
    assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("grid.vts"), "{err}");
}
