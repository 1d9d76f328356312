//! A fixed-size dense LU factorization with partial pivoting for the small
//! (N <= 5) systems of the vector field. nalgebra's LU for a generic const `N`
//! needs type-level number bounds on every caller; these twenty lines do not.

/// `P A = L U` of an `N x N` matrix, stored in place.
#[derive(Debug, Clone, Copy)]
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    perm: [usize; N],
    singular: bool,
}

impl<const N: usize> Lu<N> {
    /// Factorizes `a`.
    pub fn new(mut a: [[f64; N]; N]) -> Self {
        let mut perm: [usize; N] = core::array::from_fn(|i| i);
        let mut singular = false;
        for k in 0..N {
            let p = (k..N)
                .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
                .unwrap_or(k);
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
                for (x, p) in row.iter_mut().zip(pivot_row.iter()).skip(k + 1) {
                    *x -= l * p;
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
}
