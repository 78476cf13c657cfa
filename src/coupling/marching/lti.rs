//! Time marching of the linearised (LTI) aeroelastic system by exact discretisation
//! (physics.md §7; Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, §4.3).
//!
//! About the equilibrium x_e the perturbation z = [x − x_e; ẋ; x_1 … x_L] (the lag states
//! of the lifting-surface correction last, if any) obeys ż = A z, so over a step
//! z_{k+1} = e^{AΔt} z_k exactly (no truncation error; the matrix exponential by scaling
//! and squaring with Padé approximants, Higham 2005). Built once per linearisation and time
//! step; one step is a matrix–vector product.

use crate::coupling::stability::linearisation::Linearisation;
use nalgebra::{DMatrix, DVector};

/// The discretised LTI system.
#[derive(Clone, Debug, PartialEq)]
pub struct LtiStepper {
    /// Transition matrix e^{AΔt}.
    pub transition: DMatrix<f64>,
    /// The ẍ rows of A (n × size): the modal acceleration of a state.
    pub acceleration_rows: DMatrix<f64>,
    /// Equilibrium modal displacements x_e.
    pub x_eq: Vec<f64>,
    pub dt: f64,
    z: DVector<f64>,
    z_next: DVector<f64>,
}

impl LtiStepper {
    pub fn new(lin: &Linearisation, dt: f64) -> Self {
        let a = lin.state_matrix();
        let n = lin.n;
        let rows = a.rows(n, n).into_owned();
        Self::from_parts((a * dt).exp(), rows, lin.equilibrium.x.clone(), dt)
    }

    /// Rebuilds a stepper from its matrices (state restore).
    pub fn from_parts(
        transition: DMatrix<f64>,
        acceleration_rows: DMatrix<f64>,
        x_eq: Vec<f64>,
        dt: f64,
    ) -> Self {
        let size = transition.nrows();
        Self {
            transition,
            acceleration_rows,
            x_eq,
            dt,
            z: DVector::zeros(size),
            z_next: DVector::zeros(size),
        }
    }

    fn load(&mut self, x: &[f64], v: &[f64], lag: &[f64]) {
        let n = x.len();
        for i in 0..n {
            self.z[i] = x[i] - self.x_eq[i];
            self.z[n + i] = v[i];
        }
        for (z, l) in self.z.iter_mut().skip(2 * n).zip(lag) {
            *z = *l;
        }
    }

    /// Advances modal displacement `x`, velocity `v` and the lag states `lag` by one step.
    /// Allocation-free.
    pub fn step(&mut self, x: &mut [f64], v: &mut [f64], lag: &mut [f64]) {
        let n = x.len();
        self.load(x, v, lag);
        self.z_next.gemv(1.0, &self.transition, &self.z, 0.0);
        for i in 0..n {
            x[i] = self.x_eq[i] + self.z_next[i];
            v[i] = self.z_next[n + i];
        }
        for (l, z) in lag.iter_mut().zip(self.z_next.iter().skip(2 * n)) {
            *l = *z;
        }
    }

    /// The modal acceleration of a state (the ẍ rows of A applied to z) into `out`.
    pub fn acceleration(&self, x: &[f64], v: &[f64], lag: &[f64], out: &mut [f64]) {
        let n = x.len();
        for (r, o) in out.iter_mut().enumerate() {
            let mut a = 0.0;
            for i in 0..n {
                a += self.acceleration_rows[(r, i)] * (x[i] - self.x_eq[i])
                    + self.acceleration_rows[(r, n + i)] * v[i];
            }
            for (i, l) in lag.iter().enumerate() {
                a += self.acceleration_rows[(r, 2 * n + i)] * l;
            }
            *o = a;
        }
    }
}
