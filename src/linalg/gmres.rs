//! Restarted GMRES with right preconditioning (Saad and Schultz 1986), on flat vectors of a
//! real or complex [`SystemScalar`].
//!
//! Solves `A x = b` for an operator given as a closure; the preconditioner `M^-1` is applied
//! on the right, `A M^-1 y = b`, `x = M^-1 y`, so the residual norm GMRES minimises is that of
//! the original system. In the complex case the inner product is `<a, b> = sum conj(a) b` and
//! the Hessenberg matrix is reduced by complex Givens rotations with a real cosine.

use rayon::prelude::*;

use crate::linalg::SystemScalar;

/// Result of a GMRES solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrylovReport {
    /// Krylov iterations (operator applications) used.
    pub iterations: usize,
    /// Final residual norm relative to `|b|`.
    pub relative_residual: f64,
}

/// Scratch space of a GMRES solve of dimension `n` with at most `m` Krylov vectors, and the
/// state of one cycle.
#[derive(Debug, Clone)]
pub struct Gmres<S = f64> {
    m: usize,
    basis: Vec<Vec<S>>,
    preconditioned: Vec<S>,
    w: Vec<S>,
    h: Vec<Vec<S>>,
    /// The rotated right-hand side `|b| Q^H e_1` of the least-squares problem.
    g: Vec<S>,
    /// The Givens rotations, `[c, s; -conj(s), c]`.
    cs: Vec<f64>,
    sn: Vec<S>,
    /// `|b|`, the iterations of the cycle, its residual estimate relative to `|b|`, and the
    /// tolerance it stops at.
    beta: f64,
    k: usize,
    relative: f64,
    tolerance: f64,
}

/// Vector entries per parallel chunk.
const CHUNK: usize = 4096;

/// The inner product `sum conj(a) b`, chunks in parallel and their sums added in order: the
/// result does not depend on the number of threads or their scheduling, so runs repeat
/// exactly.
fn dot<S: SystemScalar>(a: &[S], b: &[S]) -> S {
    let parts: Vec<S> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(a, b)| {
            a.iter()
                .zip(b)
                .fold(S::zero(), |s, (x, y)| s + x.conjugate() * *y)
        })
        .collect();
    parts.iter().fold(S::zero(), |s, p| s + *p)
}

/// `y += a x`, in parallel.
fn axpy<S: SystemScalar>(a: S, x: &[S], y: &mut [S]) {
    y.par_chunks_mut(CHUNK)
        .zip(x.par_chunks(CHUNK))
        .for_each(|(y, x)| {
            for (y, x) in y.iter_mut().zip(x) {
                *y += a * *x;
            }
        });
}

fn norm<S: SystemScalar>(a: &[S]) -> f64 {
    dot(a, a).real().sqrt()
}

impl<S: SystemScalar> Gmres<S> {
    /// Workspace for vectors of length `n` and a Krylov space of dimension `m`.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            m,
            basis: vec![vec![S::zero(); n]; m + 1],
            preconditioned: vec![S::zero(); n],
            w: vec![S::zero(); n],
            h: vec![vec![S::zero(); m]; m + 1],
            g: vec![S::zero(); m + 1],
            cs: vec![0.0; m],
            sn: vec![S::zero(); m],
            beta: 0.0,
            k: 0,
            relative: 0.0,
            tolerance: 0.0,
        }
    }

    /// Solves `A x = b` from `x = 0` to a relative residual `tolerance`, with one cycle of at
    /// most `m` iterations. `apply(v, out)` computes `out = A v`; `precondition(v, out)`
    /// computes `out = M^-1 v`.
    pub fn solve(
        &mut self,
        b: &[S],
        x: &mut [S],
        tolerance: f64,
        mut apply: impl FnMut(&[S], &mut [S]),
        mut precondition: impl FnMut(&[S], &mut [S]),
    ) -> KrylovReport {
        let [report] = solve_batch(
            [self],
            [b],
            [x],
            [tolerance],
            |[(v, out)]| apply(v, out),
            |[(v, out)]| precondition(v, out),
        );
        report
    }

    /// Starts a cycle on `A x = b`; whether it has anything to do.
    fn start(&mut self, b: &[S], tolerance: f64) -> bool {
        self.beta = norm(b);
        self.k = 0;
        self.relative = if self.beta == 0.0 { 0.0 } else { 1.0 };
        self.tolerance = tolerance;
        if self.beta > 0.0 {
            for (v, bi) in self.basis[0].iter_mut().zip(b) {
                *v = bi.unscale(self.beta);
            }
            self.g.fill(S::zero());
            self.g[0] = S::from_real(self.beta);
        }
        self.active()
    }

    /// Whether the cycle goes on: not yet converged and Krylov vectors left.
    fn active(&self) -> bool {
        self.k < self.m && self.relative > self.tolerance
    }

    /// The newest Krylov vector and the space its preconditioned image goes to.
    fn precondition_pair(&mut self) -> (&[S], &mut [S]) {
        (&self.basis[self.k], &mut self.preconditioned)
    }

    /// The preconditioned vector and the space its image under `A` goes to.
    fn apply_pair(&mut self) -> (&[S], &mut [S]) {
        (&self.preconditioned, &mut self.w)
    }

    /// Adds `w = A M^-1 v_k` to the Krylov space: modified Gram-Schmidt, then the Givens
    /// rotations that keep the Hessenberg matrix triangular, `[c, s; -conj(s), c]` with a real
    /// cosine `c`, which zeroes the real subdiagonal entry.
    fn extend(&mut self) {
        let k = self.k;
        for i in 0..=k {
            let hik = dot(&self.basis[i], &self.w);
            self.h[i][k] = hik;
            axpy(-hik, &self.basis[i], &mut self.w);
        }
        let hn = norm(&self.w);
        self.h[k + 1][k] = S::from_real(hn);
        if hn > 0.0 {
            for (v, w) in self.basis[k + 1].iter_mut().zip(&self.w) {
                *v = w.unscale(hn);
            }
        }
        for i in 0..k {
            let (a, b) = (self.h[i][k], self.h[i + 1][k]);
            self.h[i][k] = a.scale(self.cs[i]) + self.sn[i] * b;
            self.h[i + 1][k] = -self.sn[i].conjugate() * a + b.scale(self.cs[i]);
        }
        let (a, b) = (self.h[k][k], self.h[k + 1][k]);
        let r = a.modulus().hypot(b.modulus());
        // The phase of the diagonal entry, 1 where it vanishes.
        let phase = if a.modulus() > 0.0 {
            a.unscale(a.modulus())
        } else {
            S::one()
        };
        self.cs[k] = a.modulus() / r;
        self.sn[k] = (phase * b.conjugate()).unscale(r);
        self.h[k][k] = phase.scale(r);
        self.h[k + 1][k] = S::zero();
        self.g[k + 1] = -self.sn[k].conjugate() * self.g[k];
        self.g[k] = self.g[k].scale(self.cs[k]);
        self.relative = self.g[k + 1].modulus() / self.beta;
        self.k += 1;
    }

    /// Back substitution for `y`, then `V y` in the space the final preconditioning
    /// hands to the preconditioner.
    fn combine(&mut self) {
        let k = self.k;
        let mut y = vec![S::zero(); k];
        for i in (0..k).rev() {
            let s = (i + 1..k).fold(S::zero(), |s, j| s + self.h[i][j] * y[j]);
            y[i] = (self.g[i] - s) / self.h[i][i];
        }
        self.w.fill(S::zero());
        for (i, yi) in y.iter().enumerate() {
            axpy(*yi, &self.basis[i], &mut self.w);
        }
    }

    fn report(&self) -> KrylovReport {
        KrylovReport {
            iterations: self.k,
            relative_residual: self.relative,
        }
    }
}

/// Solves `B` systems `A_b x_b = b_b` at once, each from `x_b = 0` to its own relative
/// `tolerance` with one cycle of its `solver`: every iteration preconditions and applies the
/// newest Krylov vector of all systems still iterating in one call, so an operator and a
/// preconditioner that are cheaper per vector in a batch (blocks read once for all) are
/// called that way. `apply` and `precondition` receive `(v, out)` for every system (those
/// that have stopped too; their `out` is not used) and compute `out = A v`, `out = M^-1 v`.
pub fn solve_batch<S: SystemScalar, const B: usize>(
    solvers: [&mut Gmres<S>; B],
    b: [&[S]; B],
    x: [&mut [S]; B],
    tolerance: [f64; B],
    mut apply: impl FnMut([(&[S], &mut [S]); B]),
    mut precondition: impl FnMut([(&[S], &mut [S]); B]),
) -> [KrylovReport; B] {
    let mut solvers = solvers;
    let mut running = false;
    for (s, (b, t)) in solvers.iter_mut().zip(b.iter().zip(tolerance)) {
        running |= s.start(b, t);
    }
    while running {
        precondition(solvers.each_mut().map(|s| s.precondition_pair()));
        apply(solvers.each_mut().map(|s| s.apply_pair()));
        running = false;
        for s in solvers.iter_mut().filter(|s| s.active()) {
            s.extend();
            running |= s.active();
        }
    }
    for s in solvers.iter_mut() {
        s.combine();
    }
    let mut x = x.into_iter();
    precondition(solvers.each_ref().map(|s| {
        let out = x.next().expect("one solution vector per system");
        (&s.w[..], out)
    }));
    solvers.map(|s| s.report())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A non-symmetric tridiagonal system: GMRES with n iterations solves it exactly, and a
    /// Jacobi preconditioner gives the same solution.
    #[test]
    fn solves_a_nonsymmetric_system() {
        let n = 20;
        let apply = |v: &[f64], out: &mut [f64]| {
            for i in 0..n {
                let left = if i > 0 { v[i - 1] } else { 0.0 };
                let right = if i + 1 < n { v[i + 1] } else { 0.0 };
                out[i] = 4.0 * v[i] - 1.5 * left + 0.5 * right;
            }
        };
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 1.0).collect();
        let mut x = vec![0.0; n];
        let mut gmres = Gmres::new(n, n);
        let report = gmres.solve(&b, &mut x, 1e-13, apply, |v, out| out.copy_from_slice(v));
        assert!(report.relative_residual < 1e-13);
        let mut ax = vec![0.0; n];
        apply(&x, &mut ax);
        for i in 0..n {
            assert!((ax[i] - b[i]).abs() < 1e-12);
        }
        let mut xj = vec![0.0; n];
        gmres.solve(&b, &mut xj, 1e-13, apply, |v, out| {
            for i in 0..n {
                out[i] = v[i] / 4.0;
            }
        });
        for i in 0..n {
            assert!((xj[i] - x[i]).abs() < 1e-11);
        }
    }

    /// A complex shifted system `(T + i w I) x = b` with a non-symmetric real tridiagonal `T`,
    /// the shape of the frequency-domain tangent equations: GMRES with `n` iterations solves
    /// it to round-off, checked against the operator itself and, split into real and
    /// imaginary parts, against the equivalent real system of twice the size.
    #[test]
    fn solves_a_complex_shifted_system() {
        use nalgebra::Complex;
        let n = 24;
        let w = 0.7;
        let tridiagonal = |v: &[f64], out: &mut [f64]| {
            for i in 0..v.len() {
                let left = if i > 0 { v[i - 1] } else { 0.0 };
                let right = if i + 1 < v.len() { v[i + 1] } else { 0.0 };
                out[i] = 3.0 * v[i] - 1.2 * left + 0.4 * right;
            }
        };
        let apply = |v: &[Complex<f64>], out: &mut [Complex<f64>]| {
            let (re, im): (Vec<f64>, Vec<f64>) = v.iter().map(|z| (z.re, z.im)).unzip();
            let (mut tre, mut tim) = (vec![0.0; n], vec![0.0; n]);
            tridiagonal(&re, &mut tre);
            tridiagonal(&im, &mut tim);
            for i in 0..n {
                out[i] = Complex::new(tre[i], tim[i]) + Complex::i() * w * v[i];
            }
        };
        let b: Vec<Complex<f64>> = (0..n)
            .map(|i| Complex::new((i as f64).sin() + 1.0, (0.3 * i as f64).cos()))
            .collect();
        let mut x = vec![Complex::new(0.0, 0.0); n];
        let report =
            Gmres::new(n, n).solve(&b, &mut x, 1e-13, apply, |v, out| out.copy_from_slice(v));
        assert!(report.relative_residual < 1e-13, "{report:?}");
        let mut ax = vec![Complex::new(0.0, 0.0); n];
        apply(&x, &mut ax);
        for i in 0..n {
            assert!(
                (ax[i] - b[i]).norm() < 1e-12,
                "row {i}: {} against {}",
                ax[i],
                b[i]
            );
        }
        // The real form [T, -w I; w I, T] [x_re; x_im] = [b_re; b_im].
        let real_form = |v: &[f64], out: &mut [f64]| {
            let (re, im) = v.split_at(n);
            let (o_re, o_im) = out.split_at_mut(n);
            tridiagonal(re, o_re);
            tridiagonal(im, o_im);
            for i in 0..n {
                o_re[i] -= w * im[i];
                o_im[i] += w * re[i];
            }
        };
        let rhs: Vec<f64> = b
            .iter()
            .map(|z| z.re)
            .chain(b.iter().map(|z| z.im))
            .collect();
        let mut y = vec![0.0; 2 * n];
        Gmres::new(2 * n, 2 * n).solve(&rhs, &mut y, 1e-13, real_form, |v, out| {
            out.copy_from_slice(v)
        });
        for i in 0..n {
            let z = Complex::new(y[i], y[n + i]);
            assert!((z - x[i]).norm() < 1e-11, "row {i}: {z} against {}", x[i]);
        }
    }

    /// Solved as a batch, each system of two (one of them converging in fewer iterations,
    /// one with a zero right-hand side) gets what it gets solved alone.
    #[test]
    fn a_batch_solves_each_system_as_alone() {
        let n = 30;
        let operator = |shift: f64| {
            move |v: &[f64], out: &mut [f64]| {
                for i in 0..v.len() {
                    let left = if i > 0 { v[i - 1] } else { 0.0 };
                    let right = if i + 1 < v.len() { v[i + 1] } else { 0.0 };
                    out[i] = (2.5 + shift) * v[i] - 1.0 * left + 0.3 * right;
                }
            }
        };
        let jacobi = |shift: f64| {
            move |v: &[f64], out: &mut [f64]| {
                for (o, x) in out.iter_mut().zip(v) {
                    *o = x / (2.5 + shift);
                }
            }
        };
        let shifts = [0.0, 3.0, 1.0];
        let rhs: [Vec<f64>; 3] = std::array::from_fn(|s| {
            (0..n)
                .map(|i| {
                    if s == 2 {
                        0.0
                    } else {
                        (i as f64 + s as f64).sin() + 0.5
                    }
                })
                .collect()
        });
        let alone: Vec<(Vec<f64>, KrylovReport)> = (0..3)
            .map(|s| {
                let mut x = vec![0.0; n];
                let report = Gmres::new(n, 20).solve(
                    &rhs[s],
                    &mut x,
                    1e-10,
                    operator(shifts[s]),
                    jacobi(shifts[s]),
                );
                (x, report)
            })
            .collect();
        let mut solvers: [Gmres; 3] = std::array::from_fn(|_| Gmres::new(n, 20));
        let mut xs: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n]);
        let [x0, x1, x2] = &mut xs;
        let reports = solve_batch(
            solvers.each_mut(),
            [&rhs[0][..], &rhs[1][..], &rhs[2][..]],
            [&mut x0[..], &mut x1[..], &mut x2[..]],
            [1e-10; 3],
            |pairs| {
                for (s, (v, out)) in pairs.into_iter().enumerate() {
                    operator(shifts[s])(v, out);
                }
            },
            |pairs| {
                for (s, (v, out)) in pairs.into_iter().enumerate() {
                    jacobi(shifts[s])(v, out);
                }
            },
        );
        assert!(reports[1].iterations < reports[0].iterations, "{reports:?}");
        assert_eq!(reports[2].iterations, 0);
        for s in 0..3 {
            assert_eq!(reports[s], alone[s].1, "system {s}");
            assert_eq!(xs[s], alone[s].0, "system {s}");
        }
    }
}
