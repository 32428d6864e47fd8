//! Restarted GMRES with right preconditioning (Saad and Schultz 1986), on flat `f64` vectors.
//!
//! Solves `A x = b` for an operator given as a closure; the preconditioner `M^-1` is applied
//! on the right, `A M^-1 y = b`, `x = M^-1 y`, so the residual norm GMRES minimises is that of
//! the original system.

use rayon::prelude::*;

/// Result of a GMRES solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrylovReport {
    /// Krylov iterations (operator applications) used.
    pub iterations: usize,
    /// Final residual norm relative to `|b|`.
    pub relative_residual: f64,
}

/// Scratch space of a GMRES solve of dimension `n` with at most `m` Krylov vectors.
#[derive(Debug, Clone)]
pub struct Gmres {
    m: usize,
    basis: Vec<Vec<f64>>,
    preconditioned: Vec<f64>,
    w: Vec<f64>,
    h: Vec<Vec<f64>>,
}

/// Vector entries per parallel chunk.
const CHUNK: usize = 4096;

/// The dot product, chunks in parallel and their sums added in order: the result does not
/// depend on the number of threads or their scheduling, so runs repeat exactly.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let parts: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>())
        .collect();
    parts.iter().sum()
}

/// `y += a x`, in parallel.
fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    y.par_chunks_mut(CHUNK)
        .zip(x.par_chunks(CHUNK))
        .for_each(|(y, x)| {
            for (y, x) in y.iter_mut().zip(x) {
                *y += a * x;
            }
        });
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

impl Gmres {
    /// Workspace for vectors of length `n` and a Krylov space of dimension `m`.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            m,
            basis: vec![vec![0.0; n]; m + 1],
            preconditioned: vec![0.0; n],
            w: vec![0.0; n],
            h: vec![vec![0.0; m]; m + 1],
        }
    }

    /// Solves `A x = b` from `x = 0` to a relative residual `tolerance`, with one cycle of at
    /// most `m` iterations. `apply(v, out)` computes `out = A v`; `precondition(v, out)`
    /// computes `out = M^-1 v`.
    pub fn solve(
        &mut self,
        b: &[f64],
        x: &mut [f64],
        tolerance: f64,
        mut apply: impl FnMut(&[f64], &mut [f64]),
        mut precondition: impl FnMut(&[f64], &mut [f64]),
    ) -> KrylovReport {
        x.fill(0.0);
        let beta = norm(b);
        if beta == 0.0 {
            return KrylovReport {
                iterations: 0,
                relative_residual: 0.0,
            };
        }
        for (v, bi) in self.basis[0].iter_mut().zip(b) {
            *v = bi / beta;
        }
        let mut g = vec![0.0; self.m + 1];
        g[0] = beta;
        let mut cs = vec![0.0; self.m];
        let mut sn = vec![0.0; self.m];
        let mut k = 0;
        let mut relative = 1.0;
        while k < self.m && relative > tolerance {
            precondition(&self.basis[k], &mut self.preconditioned);
            apply(&self.preconditioned, &mut self.w);
            // Modified Gram-Schmidt.
            for i in 0..=k {
                let hik = dot(&self.w, &self.basis[i]);
                self.h[i][k] = hik;
                axpy(-hik, &self.basis[i], &mut self.w);
            }
            let hn = norm(&self.w);
            self.h[k + 1][k] = hn;
            if hn > 0.0 {
                for (v, w) in self.basis[k + 1].iter_mut().zip(&self.w) {
                    *v = w / hn;
                }
            }
            // Givens rotations keep the Hessenberg matrix triangular.
            for i in 0..k {
                let t = cs[i] * self.h[i][k] + sn[i] * self.h[i + 1][k];
                self.h[i + 1][k] = -sn[i] * self.h[i][k] + cs[i] * self.h[i + 1][k];
                self.h[i][k] = t;
            }
            let r = self.h[k][k].hypot(self.h[k + 1][k]);
            cs[k] = self.h[k][k] / r;
            sn[k] = self.h[k + 1][k] / r;
            self.h[k][k] = r;
            self.h[k + 1][k] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            relative = g[k + 1].abs() / beta;
            k += 1;
        }
        // Back substitution for y, then x = M^-1 (V y).
        let mut y = vec![0.0; k];
        for i in (0..k).rev() {
            let s: f64 = (i + 1..k).map(|j| self.h[i][j] * y[j]).sum();
            y[i] = (g[i] - s) / self.h[i][i];
        }
        self.w.fill(0.0);
        for (i, yi) in y.iter().enumerate() {
            axpy(*yi, &self.basis[i], &mut self.w);
        }
        precondition(&self.w, x);
        KrylovReport {
            iterations: k,
            relative_residual: relative,
        }
    }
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
}
