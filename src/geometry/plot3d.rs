//! Plot3D grid files: 2-D, single block, formatted (ASCII), whole format.
//!
//! Layout (as written by common grid generators):
//!
//! ```text
//! 1                      optional block count, must be 1 (alone on the first line)
//! idim jdim [kdim]       kdim, if present, must be 1; then z values follow and are ignored
//! x(1,1) x(2,1) ...      idim * jdim x values, i fastest
//! y(1,1) y(2,1) ...      idim * jdim y values
//! [z ...]                idim * jdim z values if kdim was given
//! ```
//!
//! Values are whitespace separated, any number per line; Fortran `D` exponents (`1.0D-03`) are
//! accepted. The `i`-direction wraps around the body and the first and last `i`-lines coincide,
//! so `idim = ni + 1`; `j = 0` is the wall and `jdim = nj + 1`.

use std::fmt::Write as _;
use std::path::Path;

use super::{Grid, GridError, Metrics, check_cells};

/// Relative tolerance (of the grid extent) within which the first and last `i`-lines must
/// coincide.
const CLOSURE_TOLERANCE: f64 = 1e-9;

/// Reads a 2-D single-block formatted Plot3D O-grid (see the module documentation).
///
/// If every cell comes out with negative area (the file runs `i` counter-clockwise), `i` is
/// reversed keeping node 0 (the trailing edge), so the result has the [`Grid`] orientation. Mixed
/// signs give [`GridError::InvertedCell`] at the first cell of the wrong sign.
///
/// Errors: [`GridError::Io`] if the file cannot be read, [`GridError::Malformed`] naming the
/// problem and where it shows (line and token): a non-numeric or non-finite token, a block count
/// other than 1, zero or too small dimensions, `kdim != 1`, too few or too many values, first and
/// last `i`-lines apart, or `j = 0` not the inner (wall) ring.
pub fn read_plot3d(path: impl AsRef<Path>) -> Result<Grid, GridError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(path, &text)
}

/// Writes `grid` as a 2-D single-block formatted Plot3D file: block count line `1`, then
/// `ni + 1  nj + 1`, then x and y with `i` fastest, the first `i`-line repeated at the end.
/// Numbers are written in Rust's shortest round-trip form (`{:e}`), so [`read_plot3d`] returns the
/// identical grid.
pub fn write_plot3d(path: impl AsRef<Path>, grid: &Grid) -> Result<(), GridError> {
    let path = path.as_ref();
    let (idim, jdim) = (grid.ni + 1, grid.nj + 1);
    let mut out = String::with_capacity(2 * idim * jdim * 24 + 32);
    out.push_str("1\n");
    let _ = writeln!(out, "{idim} {jdim}");
    for coordinate in [&grid.x, &grid.y] {
        let mut count = 0;
        for j in 0..jdim {
            for i in 0..idim {
                let value = coordinate[j * grid.ni + i % grid.ni];
                let _ = write!(out, "{value:e}");
                count += 1;
                out.push(if count % 5 == 0 { '\n' } else { ' ' });
            }
        }
        if !out.ends_with('\n') {
            out.push('\n');
        }
    }
    std::fs::write(path, out).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A whitespace-separated token with its 1-based line number.
struct Token<'a> {
    text: &'a str,
    line: usize,
}

fn parse(path: &Path, text: &str) -> Result<Grid, GridError> {
    let malformed = |message: String| GridError::Malformed {
        path: path.to_path_buf(),
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());
    let (first_line, first) = lines
        .next()
        .ok_or_else(|| malformed("empty file: expected `idim jdim` or a block count".into()))?;
    let first_tokens: Vec<&str> = first.split_whitespace().collect();
    let (dims_line, dims_tokens) = if first_tokens.len() == 1 {
        let blocks = parse_dimension(path, first_tokens[0], first_line, "block count")?;
        if blocks != 1 {
            return Err(malformed(format!(
                "line {first_line}: block count {blocks}, only single-block grids (1) are supported"
            )));
        }
        let (k, l) = lines.next().ok_or_else(|| {
            malformed(format!(
                "line {first_line}: block count but no `idim jdim` line after it"
            ))
        })?;
        (k, l.split_whitespace().collect::<Vec<_>>())
    } else {
        (first_line, first_tokens)
    };
    if !(dims_tokens.len() == 2 || dims_tokens.len() == 3) {
        return Err(malformed(format!(
            "line {dims_line}: expected the dimensions `idim jdim` or `idim jdim 1`, found {} \
             values `{}`",
            dims_tokens.len(),
            dims_tokens.join(" ")
        )));
    }
    let idim = parse_dimension(path, dims_tokens[0], dims_line, "idim")?;
    let jdim = parse_dimension(path, dims_tokens[1], dims_line, "jdim")?;
    let has_z = dims_tokens.len() == 3;
    if has_z {
        let kdim = parse_dimension(path, dims_tokens[2], dims_line, "kdim")?;
        if kdim != 1 {
            return Err(malformed(format!(
                "line {dims_line}: kdim = {kdim}, a 2-D grid needs kdim = 1"
            )));
        }
    }
    if idim == 0 || jdim == 0 {
        return Err(malformed(format!(
            "line {dims_line}: zero dimension (idim = {idim}, jdim = {jdim})"
        )));
    }
    if idim < 4 || jdim < 2 {
        return Err(malformed(format!(
            "line {dims_line}: idim = {idim}, jdim = {jdim}; an O-grid needs idim >= 4 (the \
             closing i-line repeated) and jdim >= 2"
        )));
    }
    let nodes = idim
        .checked_mul(jdim)
        .filter(|&n| n <= 1 << 32)
        .ok_or_else(|| {
            malformed(format!(
                "line {dims_line}: idim x jdim = {idim} x {jdim} is too large"
            ))
        })?;
    let expected = nodes * if has_z { 3 } else { 2 };

    // never trust the header for the allocation: a value takes at least two characters
    let mut values = Vec::with_capacity((2 * nodes).min(text.len() / 2 + 1));
    let mut count = 0;
    for (line, content) in lines {
        for text in content.split_whitespace() {
            let token = Token { text, line };
            if count == expected {
                return Err(malformed(format!(
                    "line {}: unexpected value `{}` after the {expected} values of a {idim} x \
                     {jdim} grid",
                    token.line, token.text
                )));
            }
            let value = parse_value(path, &token)?;
            if count < 2 * nodes {
                values.push(value);
            }
            count += 1;
        }
    }
    if count < expected {
        return Err(malformed(format!(
            "found {count} coordinate values, a {idim} x {jdim} grid needs {expected} \
             ({} per coordinate)",
            nodes
        )));
    }
    let (xs, ys) = values.split_at(nodes);
    build_grid(path, idim, jdim, xs, ys)
}

fn parse_dimension(path: &Path, text: &str, line: usize, what: &str) -> Result<usize, GridError> {
    text.parse::<usize>().map_err(|_| GridError::Malformed {
        path: path.to_path_buf(),
        message: format!("line {line}: {what} `{text}` is not a non-negative integer"),
    })
}

fn parse_value(path: &Path, token: &Token<'_>) -> Result<f64, GridError> {
    let bad = |what: &str| GridError::Malformed {
        path: path.to_path_buf(),
        message: format!("line {}: `{}` is not {what}", token.line, token.text),
    };
    let value = if token.text.contains(['d', 'D']) {
        token.text.replace(['d', 'D'], "e").parse::<f64>()
    } else {
        token.text.parse::<f64>()
    }
    .map_err(|_| bad("a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(bad("a finite number"))
    }
}

/// Checks the closing `i`-line and the orientation, and drops the duplicated line.
fn build_grid(
    path: &Path,
    idim: usize,
    jdim: usize,
    xs: &[f64],
    ys: &[f64],
) -> Result<Grid, GridError> {
    let (ni, nj) = (idim - 1, jdim - 1);
    let extent = xs
        .iter()
        .chain(ys)
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    for j in 0..jdim {
        let (a, b) = (j * idim, j * idim + ni);
        let gap = (xs[a] - xs[b]).hypot(ys[a] - ys[b]);
        if gap > CLOSURE_TOLERANCE * extent {
            return Err(GridError::Malformed {
                path: path.to_path_buf(),
                message: format!(
                    "first and last i-lines do not coincide at j = {j}: ({}, {}) vs ({}, {}); an \
                     O-grid file repeats the first i-line at i = idim",
                    xs[a], ys[a], xs[b], ys[b]
                ),
            });
        }
    }
    let mut x = Vec::with_capacity(ni * jdim);
    let mut y = Vec::with_capacity(ni * jdim);
    for j in 0..jdim {
        x.extend_from_slice(&xs[j * idim..j * idim + ni]);
        y.extend_from_slice(&ys[j * idim..j * idim + ni]);
    }
    let mut grid = Grid { ni, nj, x, y };
    let total: f64 = Metrics::new(&grid).area.iter().sum();
    if total < 0.0 {
        reverse_i(&mut grid);
    }
    if ring_area(&grid, 0).abs() >= ring_area(&grid, nj).abs() {
        return Err(GridError::Malformed {
            path: path.to_path_buf(),
            message: "j = 0 must be the wall: the j = 0 ring encloses more area than the \
                      j = jdim ring"
                .to_string(),
        });
    }
    check_cells(&grid)?;
    Ok(grid)
}

/// Reverses the `i` direction keeping node 0: node `i` becomes node `(ni - i) mod ni`.
fn reverse_i(grid: &mut Grid) {
    let ni = grid.ni;
    for row in grid.x.chunks_mut(ni).chain(grid.y.chunks_mut(ni)) {
        row[1..].reverse();
    }
}

/// Signed area enclosed by ring `j` (shoelace).
fn ring_area(grid: &Grid, j: usize) -> f64 {
    0.5 * (0..grid.ni)
        .map(|i| {
            let [x0, y0] = grid.node(i, j);
            let [x1, y1] = grid.node(i + 1, j);
            x0 * y1 - x1 * y0
        })
        .sum::<f64>()
}
