//! The integrator's state: position and velocity of an `N`-coordinate model.

use differential_equations::traits::State;

/// Position and velocity of an `N`-coordinate model: the integrator's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase<const N: usize> {
    /// Generalized coordinates.
    pub q: [f64; N],
    /// Generalized velocities.
    pub v: [f64; N],
}

impl<const N: usize> State<f64> for Phase<N> {
    fn len(&self) -> usize {
        2 * N
    }
    fn get_component(&self, i: usize) -> f64 {
        if i < N {
            self.q[i]
        } else {
            self.v[i - N]
        }
    }
    fn set_component(&mut self, i: usize, value: f64) {
        if i < N {
            self.q[i] = value
        } else {
            self.v[i - N] = value
        }
    }
    fn map_components_mut<F: FnMut(usize, &mut f64)>(&mut self, mut f: F) {
        for (i, x) in self.q.iter_mut().enumerate() {
            f(i, x)
        }
        for (i, x) in self.v.iter_mut().enumerate() {
            f(i + N, x)
        }
    }
    fn zeros_like(&self) -> Self {
        Self::zeros()
    }
    fn zeros() -> Self {
        Phase {
            q: [0.0; N],
            v: [0.0; N],
        }
    }
    fn mul_add_assign(&mut self, alpha: f64, other: &Self) {
        for i in 0..N {
            self.q[i] += alpha * other.q[i];
            self.v[i] += alpha * other.v[i];
        }
    }
    fn scale_mut(&mut self, alpha: f64) {
        for i in 0..N {
            self.q[i] *= alpha;
            self.v[i] *= alpha;
        }
    }
}

impl<const N: usize> Phase<N> {
    pub(crate) fn is_finite(&self) -> bool {
        self.q.iter().chain(self.v.iter()).all(|x| x.is_finite())
    }
}
