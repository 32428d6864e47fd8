//! PNG line charts, drawn without system libraries.
//!
//! Charts are rendered by `plotters`' bitmap backend. Text is set in DejaVu Sans, embedded in
//! the binary (the `dejavu` crate) and registered in `plotters`' `ab_glyph` font table on first
//! use, so neither fontconfig nor freetype is needed at run time.
//!
//! Data are drawn as given, except points that cannot be placed on the axes: a point with a
//! non-finite coordinate or a coordinate of magnitude above [`MAX_MAGNITUDE`] is skipped, and on
//! a logarithmic axis so is a point whose value is below [`MIN_LOG_VALUE`] (zero and negative
//! values included). A line is broken where a point is skipped, so a gap in the data shows as a
//! gap in the curve.

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::{FontStyle, RGBAColor, register_font};

use super::OutputError;

/// Width of one chart panel, pixels.
pub const PANEL_WIDTH: u32 = 800;
/// Height of one chart panel, pixels.
pub const PANEL_HEIGHT: u32 = 600;
/// Largest image width or height [`save_png`] draws, pixels (41 panels across, 54 down).
pub const MAX_IMAGE_SIDE: u32 = 32_768;
/// Largest coordinate magnitude that is plotted; points beyond it are skipped.
pub const MAX_MAGNITUDE: f64 = 1e100;
/// Smallest value plotted on a logarithmic axis; points below it are skipped.
pub const MIN_LOG_VALUE: f64 = 1e-100;

/// The family name the embedded font is registered under (`plotters`' default family).
const FONT_FAMILY: &str = "sans-serif";
/// Title text size, pixels.
const TITLE_SIZE: u32 = 26;
/// Axis label text size, pixels.
const AXIS_LABEL_SIZE: u32 = 20;
/// Tick label text size, pixels.
const TICK_LABEL_SIZE: u32 = 15;
/// Legend text size, pixels.
const LEGEND_SIZE: u32 = 16;
/// Line width, pixels.
const LINE_WIDTH: u32 = 2;
/// Marker radius, pixels.
const MARKER_RADIUS: u32 = 3;
/// Fraction of the data's width added on each side of the x axis.
const X_MARGIN: f64 = 0.02;
/// Fraction of the data's height added on each side of a linear y axis.
const Y_MARGIN: f64 = 0.05;

/// Tableau 10, a palette whose colours stay apart for colour-blind readers; charts with more
/// series than this get evenly spaced hues instead.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// Points joined by straight lines (the default).
    #[default]
    Line,
    /// A filled circle at each point.
    Markers,
    /// Both: lines through the points and a circle at each.
    LineMarkers,
}

/// One curve of a chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text (the legend is drawn when a chart has more than one series).
    pub label: String,
    /// The `(x, y)` points, in drawing order.
    pub points: Vec<(f64, f64)>,
    /// How the points are drawn.
    pub style: SeriesStyle,
}

impl Series {
    /// A series of `points` labelled `label`, drawn as `style`.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: SeriesStyle) -> Self {
        Self {
            label: label.into(),
            points,
            style,
        }
    }
}

/// One chart panel: a title, labelled axes and its series.
///
/// The default is an untitled linear chart with no series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    /// Title above the panel; none is drawn when empty.
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// The curves, each in its own colour.
    pub series: Vec<Series>,
    /// Logarithmic y axis (base 10, spanning whole decades), e.g. for residual histories.
    pub log_y: bool,
    /// Values increase downward, e.g. for Cp(x/c) with negative Cp up.
    pub invert_y: bool,
}

/// Draws `charts` into one PNG at `path`, as panels of [`PANEL_WIDTH`] x [`PANEL_HEIGHT`]
/// pixels laid out row by row in `columns` columns.
///
/// `columns` is clamped to `1..=charts.len()`, so `0` means one column. The file name must end
/// in `.png`.
///
/// # Errors
/// [`OutputError::Plot`] when there are no charts, the name does not end in `.png`, the image
/// would exceed [`MAX_IMAGE_SIDE`], the embedded font cannot be loaded or drawing fails;
/// [`OutputError::Io`] when the file cannot be created.
pub fn save_png(path: &Path, charts: &[Chart], columns: usize) -> Result<(), OutputError> {
    let plot_error = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    if charts.is_empty() {
        return Err(plot_error("no charts to draw".into()));
    }
    let is_png = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        return Err(plot_error("the file name must end in .png".into()));
    }
    let columns = columns.clamp(1, charts.len());
    let rows = charts.len().div_ceil(columns);
    let side = |panels: usize, panel: u32| {
        u32::try_from(panels)
            .ok()
            .and_then(|n| n.checked_mul(panel))
            .filter(|&s| s <= MAX_IMAGE_SIDE)
    };
    let (Some(width), Some(height)) = (side(columns, PANEL_WIDTH), side(rows, PANEL_HEIGHT)) else {
        return Err(plot_error(format!(
            "{rows} x {columns} panels exceed the largest image side of {MAX_IMAGE_SIDE} pixels"
        )));
    };
    if !register_embedded_font() {
        return Err(plot_error("the embedded font could not be loaded".into()));
    }
    // Created here so that a missing directory or a read-only location reports as I/O; the
    // backend rewrites the file when it encodes the image.
    std::fs::File::create(path).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })?;

    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_error(e.to_string()))?;
    for (chart, panel) in charts.iter().zip(root.split_evenly((rows, columns))) {
        draw_chart(&panel, chart).map_err(|e| plot_error(e.to_string()))?;
    }
    root.present().map_err(|e| plot_error(e.to_string()))
}

/// Registers DejaVu Sans as the `sans-serif` family once per process; `false` if the font
/// data were rejected.
fn register_embedded_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| {
        register_font(FONT_FAMILY, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    })
}

/// Draws one chart into `area`: picks the axis ranges from the plottable points, then hands
/// over to [`draw_panel`] with a linear or a logarithmic y coordinate.
fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let runs: Vec<Vec<Vec<(f64, f64)>>> = chart
        .series
        .iter()
        .map(|s| plottable_runs(&s.points, chart.log_y))
        .collect();
    let points = || runs.iter().flatten().flatten();
    let (x0, x1) = linear_range(points().map(|p| p.0), X_MARGIN);
    let x_tick = move |v: &f64| linear_tick_label(*v, x0, x1);
    let orient = |lo: f64, hi: f64| if chart.invert_y { hi..lo } else { lo..hi };
    if chart.log_y {
        let (y0, y1) = log_range(points().map(|p| p.1));
        let y_tick = |v: &f64| log_tick_label(*v);
        draw_panel(
            area,
            chart,
            &runs,
            x0..x1,
            orient(y0, y1).log_scale(),
            &x_tick,
            &y_tick,
        )
    } else {
        let (y0, y1) = linear_range(points().map(|p| p.1), Y_MARGIN);
        let y_tick = move |v: &f64| linear_tick_label(*v, y0, y1);
        draw_panel(area, chart, &runs, x0..x1, orient(y0, y1), &x_tick, &y_tick)
    }
}

/// Draws the frame, grid, tick labels, axis labels, title, series and legend of one chart.
fn draw_panel<DB, Y>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    runs: &[Vec<Vec<(f64, f64)>>],
    x: Range<f64>,
    y: Y,
    x_tick: &dyn Fn(&f64) -> String,
    y_tick: &dyn Fn(&f64) -> String,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend,
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(85);
    if !chart.title.is_empty() {
        builder.caption(&chart.title, (FONT_FAMILY, TITLE_SIZE));
    }
    let mut ctx = builder.build_cartesian_2d(x, y)?;
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .x_label_formatter(x_tick)
        .y_label_formatter(y_tick)
        .label_style((FONT_FAMILY, TICK_LABEL_SIZE))
        .axis_desc_style((FONT_FAMILY, AXIS_LABEL_SIZE))
        .bold_line_style(BLACK.mix(0.15))
        .light_line_style(BLACK.mix(0.05))
        .draw()?;

    let count = chart.series.len();
    for (k, (series, runs)) in chart.series.iter().zip(runs).enumerate() {
        let color = series_color(k, count);
        let line = color.stroke_width(LINE_WIDTH);
        let dot = color.filled();
        let draws_line = series.style != SeriesStyle::Markers;
        let draws_markers = series.style != SeriesStyle::Line;
        if draws_line {
            for run in runs {
                ctx.draw_series(LineSeries::new(run.iter().copied(), line))?;
            }
        }
        if draws_markers {
            ctx.draw_series(
                runs.iter()
                    .flatten()
                    .map(|&p| Circle::new(p, MARKER_RADIUS, dot)),
            )?;
        }
        // The legend entry, attached to an empty series so it exists even without data.
        ctx.draw_series(std::iter::empty::<Circle<(f64, f64), u32>>())?
            .label(series.label.as_str())
            .legend(move |(px, py)| {
                let line = if draws_line { line } else { TRANSPARENT.into() };
                let dot = if draws_markers {
                    dot
                } else {
                    TRANSPARENT.filled()
                };
                EmptyElement::at((px, py))
                    + PathElement::new([(0, 0), (24, 0)], line)
                    + Circle::new((12, 0), MARKER_RADIUS, dot)
            });
    }
    if count > 1 {
        ctx.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT_FAMILY, LEGEND_SIZE))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
    }
    Ok(())
}

/// The colour of series `k` of `count`: the palette while it lasts, evenly spaced hues beyond.
fn series_color(k: usize, count: usize) -> RGBAColor {
    if count <= PALETTE.len() {
        PALETTE[k % PALETTE.len()].to_rgba()
    } else {
        HSLColor(k as f64 / count as f64, 0.75, 0.42).to_rgba()
    }
}

/// The maximal runs of consecutive plottable points (see the module docs).
fn plottable_runs(points: &[(f64, f64)], log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let in_range = |v: f64| v.is_finite() && v.abs() <= MAX_MAGNITUDE;
    let plottable =
        |&(x, y): &(f64, f64)| in_range(x) && in_range(y) && (!log_y || y >= MIN_LOG_VALUE);
    points
        .split(|p| !plottable(p))
        .filter(|run| !run.is_empty())
        .map(<[(f64, f64)]>::to_vec)
        .collect()
}

/// Smallest and largest of `values`, `None` when there are none.
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// A linear axis range: the extent of `values` widened by `margin` times its width on each
/// side. A degenerate extent (width below `1e-12` of its magnitude) is padded by 10 % of its
/// magnitude, or by 1 at zero; no values give `0..1`.
fn linear_range(values: impl Iterator<Item = f64>, margin: f64) -> (f64, f64) {
    let Some((lo, hi)) = extent(values) else {
        return (0.0, 1.0);
    };
    let magnitude = lo.abs().max(hi.abs());
    if hi - lo <= 1e-12 * magnitude {
        let pad = if magnitude > 0.0 {
            0.1 * magnitude
        } else {
            1.0
        };
        (lo - pad, hi + pad)
    } else {
        let pad = margin * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// A logarithmic axis range: the extent of the (positive) `values` widened to whole decades,
/// at least one decade; no values give `1..10`.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let Some((lo, hi)) = extent(values) else {
        return (1.0, 10.0);
    };
    let lo_decade = lo.log10().floor();
    let hi_decade = hi.log10().ceil().max(lo_decade + 1.0);
    (10f64.powf(lo_decade), 10f64.powf(hi_decade))
}

/// Tick label of `v` on a linear axis from `lo` to `hi`: fixed-point with as many decimals as
/// the tick spacing needs, or scientific when the values are very large or very small;
/// trailing zeros dropped.
fn linear_tick_label(v: f64, lo: f64, hi: f64) -> String {
    let span = (hi - lo).abs();
    if v.abs() <= 1e-9 * span {
        return "0".into();
    }
    let magnitude = lo.abs().max(hi.abs());
    // Ticks are spaced at least span / 10 apart.
    let label = if !(1e-3..1e6).contains(&magnitude) {
        let digits = ((magnitude / span).log10().ceil() + 1.0).clamp(1.0, 15.0) as usize;
        let text = format!("{v:.digits$e}");
        match text.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim_zeros(mantissa)),
            None => text,
        }
    } else {
        let decimals = (1.0 - span.log10().floor()).clamp(0.0, 15.0) as usize;
        trim_zeros(&format!("{v:.decimals$}")).to_string()
    };
    if label == "-0" { "0".into() } else { label }
}

/// Tick label of `v` on a logarithmic axis, e.g. `1e-6`.
fn log_tick_label(v: f64) -> String {
    format!("{v:.0e}")
}

/// `text` without the trailing zeros of its fraction (and without a bare trailing point).
fn trim_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_break_at_skipped_points() {
        let points = [
            (0.0, 1.0),
            (1.0, f64::NAN),
            (2.0, 2.0),
            (3.0, 3.0),
            (f64::INFINITY, 1.0),
            (5.0, -1.0),
        ];
        assert_eq!(
            plottable_runs(&points, false),
            vec![
                vec![(0.0, 1.0)],
                vec![(2.0, 2.0), (3.0, 3.0)],
                vec![(5.0, -1.0)]
            ]
        );
        // On a log axis the negative value is skipped as well.
        assert_eq!(plottable_runs(&points, true).len(), 2);
    }

    #[test]
    fn degenerate_and_empty_ranges_are_padded() {
        assert_eq!(linear_range(std::iter::empty(), 0.05), (0.0, 1.0));
        assert_eq!(linear_range([0.0, 0.0].into_iter(), 0.05), (-1.0, 1.0));
        let (lo, hi) = linear_range([2.0].into_iter(), 0.05);
        assert!((lo - 1.8).abs() < 1e-12 && (hi - 2.2).abs() < 1e-12);
        let (lo, hi) = linear_range([0.0, 10.0].into_iter(), 0.05);
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
    }

    #[test]
    fn log_range_spans_whole_decades() {
        assert_eq!(log_range(std::iter::empty()), (1.0, 10.0));
        let (lo, hi) = log_range([3e-7, 0.5].into_iter());
        assert!((lo / 1e-7 - 1.0).abs() < 1e-12 && (hi - 1.0).abs() < 1e-12);
        let (lo, hi) = log_range([1e-3].into_iter());
        assert!((lo / 1e-3 - 1.0).abs() < 1e-12 && (hi / 1e-2 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(linear_tick_label(0.5, -1.6, 1.1), "0.5");
        assert_eq!(linear_tick_label(-1.0, -1.6, 1.1), "-1");
        assert_eq!(linear_tick_label(1e-17, -1.6, 1.1), "0");
        assert_eq!(linear_tick_label(0.2, 0.0, 1.0), "0.2");
        assert_eq!(linear_tick_label(1500.0, 0.0, 3000.0), "1500");
        assert_eq!(linear_tick_label(2e-5, 0.0, 1e-4), "2e-5");
        assert_eq!(linear_tick_label(4e6, 0.0, 1e7), "4e6");
        assert_eq!(log_tick_label(1e-8), "1e-8");
    }

    #[test]
    fn many_series_get_distinct_colours() {
        for count in [3, 10, 25] {
            let colours: Vec<_> = (0..count)
                .map(|k| {
                    let c = series_color(k, count);
                    (c.0, c.1, c.2)
                })
                .collect();
            for (a, ca) in colours.iter().enumerate() {
                assert!(colours[a + 1..].iter().all(|cb| cb != ca), "{count} series");
            }
        }
    }
}
