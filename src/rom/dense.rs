//! Fixed-size dense factorizations for the small (N <= 5) systems of the
//! vector field: LU with partial pivoting for general matrices, Cholesky for
//! the symmetric positive definite mass matrices. nalgebra's for a generic
//! const `N` need type-level number bounds on every caller; these lines do not.

/// `P A = L U` of an `N x N` matrix, stored in place.
#[derive(Debug, Clone, Copy)]
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    perm: [usize; N],
    singular: bool,
}

impl<const N: usize> Lu<N> {
    /// Factorizes `a`.
    ///
    /// Plain index loops (this runs in every evaluation of the vector field);
    /// the pivot is the last entry of largest magnitude in its column.
    pub fn new(mut a: [[f64; N]; N]) -> Self {
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        let mut singular = false;
        for k in 0..N {
            let mut p = k;
            let mut best = a[k][k].abs();
            for (i, row) in a.iter().enumerate().skip(k + 1) {
                let v = row[k].abs();
                // Ties and NaN move the pivot down, as a `max_by(total_cmp)`
                // over the column would.
                if v >= best || v.is_nan() {
                    best = v;
                    p = i;
                }
            }
            if a[p][k] == 0.0 || !a[p][k].is_finite() {
                singular = true;
                continue;
            }
            a.swap(k, p);
            perm.swap(k, p);
            let pivot_row = a[k];
            for row in a.iter_mut().skip(k + 1) {
                let l = row[k] / pivot_row[k];
                row[k] = l;
                for j in k + 1..N {
                    row[j] -= l * pivot_row[j];
                }
            }
        }
        Lu {
            lu: a,
            perm,
            singular,
        }
    }

    /// Solves `A x = b` (NaN if `A` is singular).
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        if self.singular {
            return [f64::NAN; N];
        }
        let mut x: [f64; N] = core::array::from_fn(|i| b[self.perm[i]]);
        for i in 0..N {
            for j in 0..i {
                x[i] -= self.lu[i][j] * x[j];
            }
        }
        for i in (0..N).rev() {
            for j in i + 1..N {
                x[i] -= self.lu[i][j] * x[j];
            }
            x[i] /= self.lu[i][i];
        }
        x
    }
}

/// `A = L L^T` of a symmetric positive definite `N x N` matrix (a mass
/// matrix), without pivoting: cheaper than [`Lu`] in the vector field.
#[derive(Debug, Clone, Copy)]
pub struct Cholesky<const N: usize> {
    /// The lower factor; only the lower triangle is used.
    l: [[f64; N]; N],
    /// Reciprocals of the diagonal of `L`.
    inv_diag: [f64; N],
    /// False if `A` is not (numerically) positive definite.
    ok: bool,
}

impl<const N: usize> Cholesky<N> {
    /// Factorizes the symmetric `a` (only its lower triangle is read).
    #[inline]
    pub fn new(a: &[[f64; N]; N]) -> Self {
        let mut l = [[0.0; N]; N];
        let mut inv_diag = [0.0; N];
        let mut ok = true;
        for j in 0..N {
            let mut d = a[j][j];
            for x in &l[j][..j] {
                d -= x * x;
            }
            // No early exit, so that the loops unroll; a failed pivot poisons
            // the factor with NaN and `ok` records it.
            ok &= d > 0.0 && d.is_finite();
            let ljj = d.sqrt();
            l[j][j] = ljj;
            let inv = 1.0 / ljj;
            inv_diag[j] = inv;
            for i in j + 1..N {
                let mut s = a[i][j];
                for (a, b) in l[i][..j].iter().zip(&l[j][..j]) {
                    s -= a * b;
                }
                l[i][j] = s * inv;
            }
        }
        Cholesky { l, inv_diag, ok }
    }

    /// Solves `A x = b` (NaN if `A` is not positive definite).
    #[inline]
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        if !self.ok {
            return [f64::NAN; N];
        }
        let mut x = *b;
        for i in 0..N {
            for k in 0..i {
                x[i] -= self.l[i][k] * x[k];
            }
            x[i] *= self.inv_diag[i];
        }
        for i in (0..N).rev() {
            for k in i + 1..N {
                x[i] -= self.l[k][i] * x[k];
            }
            x[i] *= self.inv_diag[i];
        }
        x
    }
}

/// Dot product.
pub fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x = [1.0, -2.0, 0.5];
        let b: [f64; 3] = core::array::from_fn(|i| dot(&a[i], &x));
        let y = Lu::new(a).solve(&b);
        for i in 0..3 {
            assert!((x[i] - y[i]).abs() < 1e-14);
        }
        assert!(Lu::new([[1.0, 2.0], [2.0, 4.0]]).solve(&[1.0, 1.0])[0].is_nan());
    }

    #[test]
    fn cholesky_solves_a_positive_definite_system() {
        let a = [
            [4.0, 1.0, 0.5, -0.2],
            [1.0, 3.0, 0.3, 0.1],
            [0.5, 0.3, 2.0, 0.4],
            [-0.2, 0.1, 0.4, 1.5],
        ];
        let x = [1.0, -2.0, 0.5, 3.0];
        let b: [f64; 4] = core::array::from_fn(|i| dot(&a[i], &x));
        let y = Cholesky::new(&a).solve(&b);
        let z = Lu::new(a).solve(&b);
        for i in 0..4 {
            assert!((x[i] - y[i]).abs() < 1e-14 && (z[i] - y[i]).abs() < 1e-14);
        }
        assert!(Cholesky::new(&[[1.0, 2.0], [2.0, 4.0]]).solve(&[1.0, 1.0])[0].is_nan());
        assert!(Cholesky::new(&[[-1.0, 0.0], [0.0, 1.0]]).solve(&[1.0, 1.0])[0].is_nan());
    }
}
