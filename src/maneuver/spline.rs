//! The natural cubic interpolating spline: C2, zero second derivative at both ends.

/// A natural cubic spline through `(x_i, y_i)`, `x` strictly increasing, at least 3 knots.
///
/// The knot second derivatives `M_i` solve the tridiagonal system (`h_i = x_{i+1} - x_i`,
/// `M_0 = M_{n-1} = 0`)
/// `h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1}
///  = 6 ((y_{i+1} - y_i) / h_i - (y_i - y_{i-1}) / h_{i-1})`,
/// strictly diagonally dominant, so the Thomas algorithm needs no pivoting. On each interval the
/// spline is the cubic with those end values and end second derivatives, evaluated as a Taylor
/// polynomial about the nearer knot so that it returns `y_i` exactly at the knots.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct NaturalSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
}

impl NaturalSpline {
    /// The spline through the knots; the caller guarantees `x.len() == y.len() >= 3` and `x`
    /// strictly increasing.
    pub(super) fn new(x: Vec<f64>, y: Vec<f64>) -> Self {
        let n = x.len();
        let mut m = vec![0.0; n];
        // Forward elimination over the interior knots 1..n-1: `upper[i]` and `m[i]` hold the
        // eliminated super-diagonal and right-hand side.
        let mut upper = vec![0.0; n];
        for i in 1..n - 1 {
            let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
            let rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
            let pivot = 2.0 * (h0 + h1) - h0 * upper[i - 1];
            upper[i] = h1 / pivot;
            m[i] = (rhs - h0 * m[i - 1]) / pivot;
        }
        for i in (1..n - 1).rev() {
            m[i] -= upper[i] * m[i + 1];
        }
        Self { x, y, m }
    }

    /// The first knot.
    pub(super) fn first(&self) -> f64 {
        self.x[0]
    }

    /// The last knot.
    pub(super) fn last(&self) -> f64 {
        self.x[self.x.len() - 1]
    }

    /// The smallest and the largest value over `[x_0, x_{n-1}]`, each as `(t, S(t))`: taken at a
    /// knot, or inside an interval where the cubic's derivative
    /// `S'(x_i + b) = slope_i + M_i b + (M_{i+1} - M_i) b^2 / (2 h_i)` vanishes.
    pub(super) fn extremes(&self) -> [(f64, f64); 2] {
        let (x, m) = (&self.x, &self.m);
        let mut low = (x[0], self.y[0]);
        let mut high = low;
        let mut visit = |t: f64| {
            let value = self.eval(t)[0];
            if value < low.1 {
                low = (t, value);
            }
            if value > high.1 {
                high = (t, value);
            }
        };
        for i in 0..x.len() - 1 {
            let h = x[i + 1] - x[i];
            visit(x[i + 1]);
            let slope = self.eval(x[i])[1];
            let (a, b, c) = ((m[i + 1] - m[i]) / (2.0 * h), m[i], slope);
            let roots = if a == 0.0 {
                [(b != 0.0).then(|| -c / b), None]
            } else {
                let discriminant = b * b - 4.0 * a * c;
                if discriminant < 0.0 {
                    [None, None]
                } else {
                    // The root of the larger magnitude without cancellation, then the other
                    // from the product of the roots.
                    let q = -0.5 * (b + b.signum() * discriminant.sqrt());
                    [(q != 0.0).then(|| q / a), (q != 0.0).then(|| c / q)]
                }
            };
            for root in roots.into_iter().flatten() {
                if root > 0.0 && root < h {
                    visit(x[i] + root);
                }
            }
        }
        [low, high]
    }

    /// `[S, S', S'']` at `t`; outside `[x_0, x_{n-1}]` the end value with zero derivatives.
    pub(super) fn eval(&self, t: f64) -> [f64; 3] {
        let (x, y, m) = (&self.x, &self.y, &self.m);
        let n = x.len();
        if t < x[0] {
            return [y[0], 0.0, 0.0];
        }
        if t > x[n - 1] {
            return [y[n - 1], 0.0, 0.0];
        }
        let i = x
            .partition_point(|&xi| xi <= t)
            .saturating_sub(1)
            .min(n - 2);
        let h = x[i + 1] - x[i];
        let secant = (y[i + 1] - y[i]) / h;
        let jerk = (m[i + 1] - m[i]) / h;
        let (b, a) = (t - x[i], x[i + 1] - t);
        if b <= a {
            let slope = secant - h * (2.0 * m[i] + m[i + 1]) / 6.0;
            [
                y[i] + b * (slope + b * (m[i] / 2.0 + b * jerk / 6.0)),
                slope + b * (m[i] + b * jerk / 2.0),
                m[i] + b * jerk,
            ]
        } else {
            let slope = secant + h * (m[i] + 2.0 * m[i + 1]) / 6.0;
            [
                y[i + 1] - a * (slope - a * (m[i + 1] / 2.0 - a * jerk / 6.0)),
                slope - a * (m[i + 1] - a * jerk / 2.0),
                m[i + 1] - a * jerk,
            ]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A natural spline reproduces a straight line exactly (all `M_i = 0`), on uneven knots.
    #[test]
    fn natural_spline_reproduces_a_line() {
        let x = vec![0.0, 0.3, 1.0, 1.2, 2.5];
        let y = x.iter().map(|x| 2.0 - 3.0 * x).collect();
        let spline = NaturalSpline::new(x, y);
        for t in [0.0, 0.1, 0.3, 0.77, 1.2, 2.0, 2.5] {
            let [s, ds, dds] = spline.eval(t);
            assert!((s - (2.0 - 3.0 * t)).abs() < 1e-14, "{t}: {s}");
            assert!(
                (ds + 3.0).abs() < 1e-13 && dds.abs() < 1e-13,
                "{t}: {ds} {dds}"
            );
        }
    }

    /// Second derivatives of the spline are continuous at the knots and vanish at the ends,
    /// and the first derivative is continuous: the defining conditions of the natural spline.
    #[test]
    fn natural_spline_is_c2_with_free_ends() {
        let x = vec![0.0, 0.5, 0.9, 2.0, 2.2, 3.0];
        let y = vec![1.0, -0.5, 0.25, 2.0, 1.5, 0.0];
        let spline = NaturalSpline::new(x.clone(), y);
        let eps = 1e-9;
        for &xi in &x[1..x.len() - 1] {
            let (left, right) = (spline.eval(xi - eps), spline.eval(xi + eps));
            assert!(
                (left[1] - right[1]).abs() < 1e-7,
                "{xi}: {left:?} {right:?}"
            );
            assert!(
                (left[2] - right[2]).abs() < 1e-7,
                "{xi}: {left:?} {right:?}"
            );
        }
        assert!(spline.eval(0.0)[2].abs() < 1e-12 && spline.eval(3.0)[2].abs() < 1e-12);
    }

    /// The extremes are those of the cubics between the knots, not only of the knots: a
    /// sampled search finds none beyond them, and through knots that step up the spline
    /// overshoots the highest knot.
    #[test]
    fn natural_spline_extremes_lie_between_the_knots() {
        let x = vec![0.0, 1.0, 1.1, 3.0, 3.5];
        let y = vec![0.0, 0.0, 1.0, 1.0, -0.5];
        let spline = NaturalSpline::new(x, y);
        let [(t_low, low), (t_high, high)] = spline.extremes();
        assert!(
            high > 1.0 && t_high > 1.1 && t_high < 3.0,
            "{t_high} {high}"
        );
        assert!(low <= -0.5, "{t_low} {low}");
        for step in 0..=35_000 {
            let value = spline.eval(step as f64 * 1e-4)[0];
            assert!(
                value >= low - 1e-12 && value <= high + 1e-12,
                "{step}: {value}"
            );
        }
        assert_eq!(spline.eval(t_high)[0], high);
    }
}
