//! The closed section surface every grid generator takes, and what the generators measure on
//! it.

/// A closed section surface parametrised by `u` in `[-1, 1]`: `u = -1` and `u = 1` are the
/// (sharp) trailing edge at `(1, 0)`, reached along the lower and the upper surface, `u = 0` the
/// leading edge at `(0, 0)`; the curve runs clockwise (trailing edge, lower surface, leading
/// edge, upper surface) with a non-zero tangent everywhere, and the chord from the leading to
/// the trailing edge lies inside the section.
pub trait ClosedSurface {
    /// The surface point at parameter `u`.
    fn surface_point(&self, u: f64) -> [f64; 2];
    /// The derivative `d(x, y) / du` of [`ClosedSurface::surface_point`].
    fn surface_derivative(&self, u: f64) -> [f64; 2];
    /// Whether the lower surface is the mirror image of the upper, `point(-u) = (x, -y)` for
    /// `point(u) = (x, y)`, exactly: a generator may then make its grid symmetric to the bit.
    fn is_symmetric(&self) -> bool {
        false
    }
}

/// Step of the central differences for the leading-edge curvature, in `u`.
const CURVATURE_STEP: f64 = 1e-4;

/// The leading-edge radius `1 / kappa`, `kappa = |x' y'' - y' x''| / |r'|^3` at `u = 0`, the
/// second derivative by central differences of the first.
pub fn leading_edge_radius(surface: &impl ClosedSurface) -> f64 {
    let (d0, h) = (surface.surface_derivative(0.0), CURVATURE_STEP);
    let (p, m) = (
        surface.surface_derivative(h),
        surface.surface_derivative(-h),
    );
    let d2 = [(p[0] - m[0]) / (2.0 * h), (p[1] - m[1]) / (2.0 * h)];
    d0[0].hypot(d0[1]).powi(3) / (d0[0] * d2[1] - d0[1] * d2[0]).abs()
}

/// Asserts that `surface`'s derivative is its central difference (step 1e-6) to 1e-7 at each
/// of `parameters`: the check every section's tests make.
#[cfg(test)]
pub(crate) fn assert_derivative_is_the_central_difference(
    surface: &impl ClosedSurface,
    parameters: &[f64],
) {
    let h = 1e-6;
    for &u in parameters {
        let (p, m, d) = (
            surface.surface_point(u + h),
            surface.surface_point(u - h),
            surface.surface_derivative(u),
        );
        for k in 0..2 {
            let fd = (p[k] - m[k]) / (2.0 * h);
            assert!(
                (fd - d[k]).abs() < 1e-7,
                "u = {u}, k = {k}: {fd} vs {}",
                d[k]
            );
        }
    }
}
