//! A reduced-order model of the nonlinear SE/LPT loads: the generalised forces Q(x, ẋ) and
//! the resultants as a cubic polynomial in the modal coordinates about a centre, valid in a
//! trust region of the state, with its error measured against the exact loads.
//!
//! The loads are smooth functions of the n modal displacements and velocities; about a
//! static equilibrium x_c their Taylor series
//!
//! Q(x_c + Δx, ẋ) = Q_c + K_a Δx + C_a ẋ + ½ ∂²Q (Δx, ẋ)² + ⅙ ∂³Q (Δx, ẋ)³ + O(‖(Δx, ẋ)‖⁴)
//!
//! converges fast. Along lines through the equilibrium of the ATM wing (M 2.51, 50 kPa,
//! α 0.5°) out to 1 mm at the tip, the modes weighted 1/k² and the rates those of a motion
//! at the modal frequencies, the best linear function of the line parameter misses Q by
//! ~1e−5 of |Q|, the best quadratic by ~1e−6, the best cubic by 1e−11…2e−9 (third-order
//! piston theory is cubic in ẇ, and the shock-expansion pressures are weakly nonlinear in
//! the local turns). The model is the least-squares cubic (total degree 3 in the 2n
//! normalised coordinates, (2n + 3 choose 3) terms) through exact evaluations at twice as
//! many points of the trust region — a response surface (Myers, Montgomery &
//! Anderson-Cook, *Response Surface Methodology*, 4th ed., ch. 2 and 7) that reproduces the
//! Taylor cubic to the quartic remainder without third derivatives; its measured error
//! grows as r⁴ with the trust radius r (a unit test).
//!
//! Normalised coordinates: the loads depend on the motion through the local incidences
//! ∂w/∂x and ẇ/U (the downwash (U ∂w/∂x + ẇ)/U of piston theory), so mode k is measured by
//! the largest chordwise slope it makes, z_k = (x_k − x_c,k) max|∂φ_k/∂x| / r, and its rate
//! by the largest plunge velocity, z_{n+k} = ẋ_k max|φ_k| / (U r), with r the trust radius
//! \[rad of local incidence\]. The trust region is the unit ball ‖z‖₂ ≤ 1: every state whose
//! modal incidence changes, summed in quadrature, stay within r. The error is measured, not
//! assumed: the largest difference from the exact loads at an independent set of points of
//! the ball, relative to the largest |Q| (|F|, |M|) there. A
//! model whose error exceeds the tolerance is not used; outside the ball
//! [`CubicLoads::evaluate`] answers None and the caller evaluates the exact loads
//! (fallback). Points come from a fixed pseudo-random sequence: the same fin and flight
//! condition give the same model bit for bit.

use crate::aerodynamics::gas::free_stream::FreeStream;
use crate::aerodynamics::loads::Resultants;
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::model::aeroelastic::{AeroelasticModel, ModalWorkspace};
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;

/// The resultants the model carries besides the n generalised forces: F_z, F_x, M_y (the
/// hinge moment is M_y + x_h F_z).
const RESULTANTS: usize = 3;

/// Points of the fit per polynomial term (least squares, overdetermined ×2).
const POINTS_PER_TERM: usize = 2;

/// Independent points on which the error is measured.
const CHECK_POINTS: usize = 200;

/// Most modes the model is fitted for: 8 modes are 16 variables, 969 terms, 2 138 exact
/// evaluations and a 1 938 × 969 least-squares solve (~1.2 s in all; the evaluations grow as
/// n³, the solve as n⁹: 16 modes would need 6 545 terms and a 0.7 GB matrix).
pub const MAX_MODES: usize = 8;

/// The first trust radius of [`CubicLoads::fit`] \[rad of local incidence\] (0.57°), and
/// its most fits.
const INITIAL_RADIUS: f64 = 0.01;
pub const RADIUS_TRIALS: usize = 3;

/// Number of terms of a polynomial of total degree ≤ 3 in `dim` variables, (dim + 3 choose 3).
pub fn cubic_terms(dim: usize) -> usize {
    (dim + 1) * (dim + 2) * (dim + 3) / 6
}

/// Exact load evaluations of one fit in `dim` variables: two per term and the check points.
pub fn fit_evaluations(dim: usize) -> usize {
    POINTS_PER_TERM * cubic_terms(dim) + CHECK_POINTS
}

/// The monomial basis 1, z_i, z_i z_j (i ≤ j), z_i z_j z_k (i ≤ j ≤ k) of `dim` variables:
/// the index pairs of the quadratic terms and, per cubic term, (quadratic term, k).
#[derive(Clone, Debug, PartialEq)]
struct CubicBasis {
    dim: usize,
    pairs: Vec<(u16, u16)>,
    triples: Vec<(u16, u16)>,
}

impl CubicBasis {
    fn new(dim: usize) -> Self {
        let mut pairs = Vec::new();
        for i in 0..dim {
            for j in i..dim {
                pairs.push((i as u16, j as u16));
            }
        }
        let mut triples = Vec::new();
        for (p, &(_, j)) in pairs.iter().enumerate() {
            for k in j as usize..dim {
                triples.push((p as u16, k as u16));
            }
        }
        Self {
            dim,
            pairs,
            triples,
        }
    }

    fn len(&self) -> usize {
        1 + self.dim + self.pairs.len() + self.triples.len()
    }

    /// The monomials of `z` into `out` (`self.len()` values). Allocation-free.
    fn monomials(&self, z: &[f64], out: &mut [f64]) {
        let d = self.dim;
        out[0] = 1.0;
        out[1..=d].copy_from_slice(z);
        let (linear, rest) = out.split_at_mut(1 + d);
        let (quadratic, cubic) = rest.split_at_mut(self.pairs.len());
        for (m, &(i, j)) in quadratic.iter_mut().zip(&self.pairs) {
            *m = linear[1 + i as usize] * linear[1 + j as usize];
        }
        for (m, &(p, k)) in cubic.iter_mut().zip(&self.triples) {
            *m = quadratic[p as usize] * z[k as usize];
        }
    }
}

/// SplitMix64 (Steele, Lea & Flood, OOPSLA 2014): the fixed point sequence of the fit.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A point uniformly distributed in the unit ball of `out.len()` dimensions (a normal
    /// vector, Box–Muller, normalised, at radius u^(1/d)).
    fn in_ball(&mut self, out: &mut [f64]) {
        for pair in out.chunks_mut(2) {
            let (u, v) = (self.uniform(), self.uniform());
            let r = (-2.0 * u.ln()).sqrt();
            let phi = 2.0 * std::f64::consts::PI * v;
            pair[0] = r * phi.cos();
            if let Some(second) = pair.get_mut(1) {
                *second = r * phi.sin();
            }
        }
        let norm = out.iter().map(|v| v * v).sum::<f64>().sqrt();
        let radius = self.uniform().powf(1.0 / out.len() as f64);
        out.iter_mut().for_each(|v| *v *= radius / norm);
    }
}

/// A least-squares cubic of `outputs` functions of `dim` variables over the unit ball, and
/// its measured error.
#[derive(Clone, Debug, PartialEq)]
struct CubicFit {
    basis: CubicBasis,
    outputs: usize,
    /// Term-major coefficients (term t, output r at t·outputs + r).
    coefficients: Vec<f64>,
    /// The largest error at the check points, per output group, relative to the group's
    /// largest value there.
    error: Vec<f64>,
}

impl CubicFit {
    /// Fits `f(z, out)` (the values of `outputs` functions at z) over the unit ball;
    /// `groups` splits the outputs into groups that share an error scale (their lengths add
    /// up to `outputs`).
    fn new<E>(
        dim: usize,
        outputs: usize,
        groups: &[usize],
        mut f: impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    ) -> Result<Self, E> {
        let basis = CubicBasis::new(dim);
        let terms = basis.len();
        let points = POINTS_PER_TERM * terms;
        let mut rng = SplitMix(0x5eed_cab1_c10a_d500 ^ dim as u64);
        let mut z = vec![0.0; dim];
        let mut m = vec![0.0; terms];
        let mut value = vec![0.0; outputs];
        let mut a = Mat::<f64>::zeros(points, terms);
        let mut b = Mat::<f64>::zeros(points, outputs);
        for p in 0..points {
            // the centre itself first, then the ball
            if p > 0 {
                rng.in_ball(&mut z);
            }
            basis.monomials(&z, &mut m);
            f(&z, &mut value)?;
            for (t, v) in m.iter().enumerate() {
                a[(p, t)] = *v;
            }
            for (r, v) in value.iter().enumerate() {
                b[(p, r)] = *v;
            }
        }
        let x = a.qr().solve_lstsq(&b);
        let mut coefficients = vec![0.0; terms * outputs];
        for t in 0..terms {
            for r in 0..outputs {
                coefficients[t * outputs + r] = x[(t, r)];
            }
        }
        let mut fit = Self {
            basis,
            outputs,
            coefficients,
            error: Vec::new(),
        };
        // the error at independent points
        let mut worst = vec![0.0f64; outputs];
        let mut scale = vec![0.0f64; outputs];
        let mut model = vec![0.0; outputs];
        for _ in 0..CHECK_POINTS {
            rng.in_ball(&mut z);
            f(&z, &mut value)?;
            fit.evaluate(&z, &mut m, &mut model);
            for r in 0..outputs {
                worst[r] = worst[r].max((model[r] - value[r]).abs());
                scale[r] = scale[r].max(value[r].abs());
            }
        }
        let mut start = 0;
        for &len in groups {
            let group = start..start + len;
            start += len;
            let s = scale[group.clone()].iter().copied().fold(0.0, f64::max);
            let e = worst[group].iter().copied().fold(0.0, f64::max);
            fit.error.push(if s > 0.0 { e / s } else { e });
        }
        Ok(fit)
    }

    /// The fitted values at z into `out`; `m` is scratch of `self.basis.len()` values.
    /// Allocation-free.
    fn evaluate(&self, z: &[f64], m: &mut [f64], out: &mut [f64]) {
        self.basis.monomials(z, m);
        out.iter_mut().for_each(|o| *o = 0.0);
        for (c, &mt) in self.coefficients.chunks_exact(self.outputs).zip(m.iter()) {
            for (o, c) in out.iter_mut().zip(c) {
                *o += c * mt;
            }
        }
    }
}

/// The cubic load model of one fin at one flight condition (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct CubicLoads {
    fit: CubicFit,
    /// x_c (n modal displacements).
    centre: Vec<f64>,
    /// max|∂φ_k/∂x|/r (displacements) and max|φ_k|/(U r) (velocities), 2n values.
    inv_scale: Vec<f64>,
    /// The trust radius r \[rad of local incidence\] (module docs).
    pub radius: f64,
    /// Hinge-line position x_h \[m\].
    hinge_x: f64,
    /// The flight condition of the fit.
    fs: FreeStream,
}

/// Scratch space of [`CubicLoads::evaluate`]: normalised coordinates, monomials, outputs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CubicScratch {
    z: Vec<f64>,
    m: Vec<f64>,
    out: Vec<f64>,
}

impl CubicLoads {
    /// Fits the model of `model`'s loads at `fs` about `centre` (a static equilibrium) with
    /// trust radius `radius` \[rad of local incidence\]: (2n + 3 choose 3) · 2 + 200 exact load
    /// evaluations and one least-squares solve. Errors only if the exact loads are out of
    /// the envelope somewhere in the trust region.
    pub fn new(
        model: &AeroelasticModel,
        fs: &FreeStream,
        centre: &[f64],
        radius: f64,
    ) -> Result<Self, OutOfEnvelope> {
        let n = model.mode_count();
        let mesh = &model.structure.mesh;
        let mut inv_scale = vec![0.0; 2 * n];
        for k in 0..n {
            // the largest chordwise slope and displacement of mode k per unit coordinate
            let (mut slope, mut w) = (0.0f64, 0.0f64);
            for j in 0..=mesh.n_s {
                for i in 0..=mesh.n_c {
                    let a = mesh.node(i, j);
                    w = w.max(model.mode_w(a, k).abs());
                    if i < mesh.n_c {
                        let b = mesh.node(i + 1, j);
                        let dw = model.mode_w(b, k) - model.mode_w(a, k);
                        slope = slope.max((dw / (mesh.x[b] - mesh.x[a])).abs());
                    }
                }
            }
            inv_scale[k] = slope / radius;
            inv_scale[n + k] = w / (fs.velocity * radius);
        }
        let mut ws: ModalWorkspace<f64> = model.workspace();
        let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
        let fit = CubicFit::new(2 * n, n + RESULTANTS, &[n, 2, 1], |z, out| {
            for k in 0..n {
                x[k] = centre[k] + z[k] / inv_scale[k];
                v[k] = z[n + k] / inv_scale[n + k];
            }
            let r = model.modal_loads(fs, &x, &v, &mut ws)?;
            out[..n].copy_from_slice(&ws.q);
            out[n..].copy_from_slice(&[r.normal_force, r.axial_force, r.pitching_moment]);
            Ok(())
        })?;
        Ok(Self {
            fit,
            centre: centre.to_vec(),
            inv_scale,
            radius,
            hinge_x: model.aero.hinge_x,
            fs: *fs,
        })
    }

    /// Scratch space for [`CubicLoads::evaluate`].
    pub fn scratch(&self) -> CubicScratch {
        CubicScratch {
            z: vec![0.0; 2 * self.centre.len()],
            m: vec![0.0; self.fit.basis.len()],
            out: vec![0.0; self.fit.outputs],
        }
    }

    /// The measured error: the largest of that of the generalised forces (relative to the
    /// largest |Q_k|), of the forces F_z, F_x (relative to the largest of |F_z|, |F_x|) and of
    /// the moment M_y, each over the check points of the trust region (module docs).
    pub fn error(&self) -> f64 {
        self.fit.error.iter().copied().fold(0.0, f64::max)
    }

    /// The flight condition the model belongs to.
    pub fn free_stream(&self) -> &FreeStream {
        &self.fs
    }

    /// The model of the largest trust radius (from 0.01 rad, at most [`RADIUS_TRIALS`] fits,
    /// each radius scaled by min(2, 0.9 (tolerance/error)^¼) from the last, the error of a
    /// cubic growing as r⁴, or halved where the exact loads leave the shock-expansion
    /// envelope inside the region) whose measured error is within `tolerance`; None if no
    /// fit reaches it, or if the fin has more than [`MAX_MODES`] modes (the caller keeps the
    /// exact loads).
    pub fn fit(
        model: &AeroelasticModel,
        fs: &FreeStream,
        centre: &[f64],
        tolerance: f64,
    ) -> Option<Self> {
        if model.mode_count() > MAX_MODES {
            return None;
        }
        let mut radius = INITIAL_RADIUS;
        let mut best: Option<Self> = None;
        for _ in 0..RADIUS_TRIALS {
            let Ok(fit) = Self::new(model, fs, centre, radius) else {
                if best.is_some() {
                    break;
                }
                radius *= 0.5;
                continue;
            };
            let e = fit.error();
            let factor = if e > 0.0 {
                (0.9 * (tolerance / e).powf(0.25)).min(2.0)
            } else {
                2.0
            };
            if e <= tolerance {
                best = Some(fit);
                if factor < 1.05 {
                    break;
                }
            } else if best.is_some() {
                break;
            }
            radius *= factor;
        }
        best
    }

    /// The model's Q(x, ẋ) into `q` and its resultants, or None (q untouched) when (x, ẋ)
    /// lies outside the trust region. Allocation-free.
    pub fn evaluate(
        &self,
        x: &[f64],
        v: &[f64],
        scratch: &mut CubicScratch,
        q: &mut [f64],
    ) -> Option<Resultants<f64>> {
        let n = self.centre.len();
        let s = scratch;
        let mut norm = 0.0;
        for k in 0..n {
            let (a, b) = (
                (x[k] - self.centre[k]) * self.inv_scale[k],
                v[k] * self.inv_scale[n + k],
            );
            s.z[k] = a;
            s.z[n + k] = b;
            norm += a * a + b * b;
        }
        if norm.is_nan() || norm > 1.0 {
            return None;
        }
        self.fit.evaluate(&s.z, &mut s.m, &mut s.out);
        q.copy_from_slice(&s.out[..n]);
        let [fz, fx, my] = [s.out[n], s.out[n + 1], s.out[n + 2]];
        Some(Resultants {
            normal_force: fz,
            axial_force: fx,
            pitching_moment: my,
            hinge_moment: my + fz * self.hinge_x,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::gas::free_stream::FlowCondition;
    use crate::coupling::equilibrium::EquilibriumParams;
    use crate::coupling::model::modal_terms::ModalTerms;
    use crate::coupling::simulation::{Inputs, LoadModel, Simulation, SimulationSettings};
    use crate::coupling::stability::linearisation::linearise;
    use crate::geometry::Fin;

    fn atm() -> (AeroelasticModel, FreeStream, Vec<f64>) {
        let model = AeroelasticModel::new(&Fin::default(), Default::default()).unwrap();
        let fs = FreeStream::new(FlowCondition {
            mach: 2.51,
            dynamic_pressure: 50e3,
            alpha: 0.5f64.to_radians(),
            static_temperature: None,
        })
        .unwrap();
        let n = model.mode_count();
        let lin = linearise(
            &model,
            &fs,
            ModalTerms::default(),
            &vec![0.0; n],
            0.0,
            EquilibriumParams::default(),
        )
        .unwrap();
        (model, fs, lin.equilibrium.x)
    }

    /// The ATM wing's loads: the measured error holds at fresh points of the trust region
    /// (another sequence), shrinks as r⁴ with the radius (the quartic remainder), and a
    /// state outside the region is refused.
    #[test]
    fn the_atm_fit_keeps_its_measured_error_and_its_order() {
        let (model, fs, centre) = atm();
        let n = model.mode_count();
        let big = CubicLoads::new(&model, &fs, &centre, 0.01).unwrap();
        let mut scratch = big.scratch();
        let small = CubicLoads::new(&model, &fs, &centre, 0.005).unwrap();
        let ratio = big.error() / small.error();
        assert!(
            (8.0..32.0).contains(&ratio),
            "{} {}",
            big.error(),
            small.error()
        );
        let mut rng = SplitMix(99);
        let mut ws = model.workspace::<f64>();
        let (mut z, mut x, mut v, mut q) =
            (vec![0.0; 2 * n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        for _ in 0..40 {
            rng.in_ball(&mut z);
            for k in 0..n {
                x[k] = centre[k] + z[k] / big.inv_scale[k];
                v[k] = z[n + k] / big.inv_scale[n + k];
            }
            big.evaluate(&x, &v, &mut scratch, &mut q).expect("inside");
            model.modal_loads(&fs, &x, &v, &mut ws).unwrap();
            for (a, b) in q.iter().zip(&ws.q) {
                worst = worst.max((a - b).abs());
                scale = scale.max(b.abs());
            }
        }
        assert!(
            worst / scale <= 2.0 * big.error(),
            "{} vs {}",
            worst / scale,
            big.error()
        );
        x.copy_from_slice(&centre);
        x[0] += 1.01 / big.inv_scale[0];
        v.iter_mut().for_each(|v| *v = 0.0);
        assert!(big.evaluate(&x, &v, &mut scratch, &mut q).is_none());
    }

    /// End to end: 0.5 s of the clamped ATM wing with exact and with reduced-order loads
    /// (fitted at the start), in an oscillation of 0.5 mm at the tip (inside the trust
    /// region) and of ~10 mm (outside: the fallback): the same response within the coupling tolerance's order.
    #[test]
    fn reduced_loads_follow_the_exact_path() {
        let inputs = Inputs {
            mach: 2.51,
            q: 50e3,
            alpha: 0.5f64.to_radians(),
            delta: 0.0,
        };
        for (v0, inside) in [(0.08, true), (2.0, false)] {
            let run = |load_model| {
                let settings = SimulationSettings {
                    initial_modal_velocity: v0,
                    load_model,
                    ..SimulationSettings::default()
                };
                let mut sim = Simulation::new(&Fin::default(), settings, inputs).unwrap();
                let mut tip = Vec::new();
                for _ in 0..500 {
                    sim.advance(1e-3).unwrap();
                    tip.push(sim.outputs().tip_deflection);
                }
                let (model, count) = sim.load_evaluations().unwrap();
                (tip, count, model.is_some())
            };
            let (exact, _, _) = run(LoadModel::Exact);
            let (reduced, count, fitted) = run(LoadModel::Cubic { tolerance: 1e-8 });
            assert!(fitted);
            let scale = exact.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let diff = exact
                .iter()
                .zip(&reduced)
                .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
            assert!(diff <= 1e-9 * scale, "v0 {v0}: {diff:e} of {scale:e}");
            let share = count.reduced as f64 / (count.exact + count.reduced) as f64;
            assert_eq!(share > 0.9, inside, "{count:?}");
            assert_eq!(share < 0.5, !inside, "{count:?}");
        }
    }

    /// The fit policy of `LoadModel::Cubic`: fitted at the start; a new incidence drops the
    /// model and it is fitted again once the sub-iteration has spent one fit's worth of
    /// exact evaluations at it, the same model as one fitted at the start at that condition;
    /// a new actuator command keeps it.
    #[test]
    fn a_new_condition_is_fitted_after_one_fits_worth_of_exact_evaluations() {
        let inputs = Inputs {
            mach: 2.51,
            q: 50e3,
            alpha: 0.5f64.to_radians(),
            delta: 0.0,
        };
        let settings = SimulationSettings {
            initial_modal_velocity: 0.02,
            load_model: LoadModel::Cubic { tolerance: 1e-8 },
            ..SimulationSettings::default()
        };
        let mut sim = Simulation::new(&Fin::default(), settings, inputs).unwrap();
        let fitted = |sim: &Simulation| sim.load_evaluations().unwrap().0.is_some();
        assert!(fitted(&sim));
        let initial = sim.load_evaluations().unwrap().0.unwrap().clone();
        sim.advance(0.01).unwrap();
        sim.set_inputs(Inputs {
            alpha: 0.7f64.to_radians(),
            ..inputs
        })
        .unwrap();
        assert!(!fitted(&sim));
        let exact_at_change = sim.load_evaluations().unwrap().1.exact;
        let due = crate::coupling::simulation::fit_evaluations(6);
        while sim.load_evaluations().unwrap().1.exact - exact_at_change < due {
            assert!(!fitted(&sim));
            sim.advance(1e-3).unwrap();
        }
        assert!(fitted(&sim));
        let before = sim.load_evaluations().unwrap().0.unwrap().clone();
        sim.set_inputs(Inputs {
            alpha: 0.7f64.to_radians(),
            delta: 0.01,
            ..inputs
        })
        .unwrap();
        assert_eq!(sim.load_evaluations().unwrap().0, Some(&before));
        // back at the first condition: fitted again, the model of the start bit for bit
        sim.set_inputs(inputs).unwrap();
        let exact_at_change = sim.load_evaluations().unwrap().1.exact;
        while sim.load_evaluations().unwrap().1.exact - exact_at_change < due {
            sim.advance(1e-3).unwrap();
        }
        assert_eq!(sim.load_evaluations().unwrap().0, Some(&initial));
    }

    #[test]
    fn the_basis_counts_and_orders_its_terms() {
        for d in [1, 2, 3, 14] {
            assert_eq!(CubicBasis::new(d).len(), cubic_terms(d));
        }
        let b = CubicBasis::new(2);
        let mut m = vec![0.0; b.len()];
        b.monomials(&[2.0, 3.0], &mut m);
        // 1, z0, z1, z0², z0 z1, z1², z0³, z0² z1, z0 z1², z1³
        assert_eq!(m, [1.0, 2.0, 3.0, 4.0, 6.0, 9.0, 8.0, 12.0, 18.0, 27.0]);
    }

    #[test]
    fn points_fill_the_unit_ball() {
        let mut rng = SplitMix(7);
        let mut z = [0.0; 6];
        let (mut inside, mut outer) = (true, 0);
        for _ in 0..2000 {
            rng.in_ball(&mut z);
            let r = z.iter().map(|v| v * v).sum::<f64>().sqrt();
            inside &= r <= 1.0;
            // P(r > 0.9) = 1 − 0.9⁶ = 0.469 for a uniform ball
            outer += usize::from(r > 0.9);
        }
        assert!(inside);
        assert!((outer as f64 / 2000.0 - 0.469).abs() < 0.04, "{outer}");
    }

    /// A cubic is reproduced to round-off and its error measured as round-off; a quartic
    /// term is not, and the measured error shows it.
    #[test]
    fn a_cubic_is_reproduced_and_a_quartic_remainder_measured() {
        let dim = 4;
        let cubic = |z: &[f64]| {
            1.5 - z[0] + 0.3 * z[1] * z[2] + 2.0 * z[3] * z[3] * z[0] - 0.7 * z[1].powi(3)
        };
        let fit = CubicFit::new(dim, 2, &[1, 1], |z, out| {
            out[0] = cubic(z);
            out[1] = cubic(z) + 0.01 * z[2].powi(4);
            Ok::<(), ()>(())
        })
        .unwrap();
        assert!(fit.error[0] < 1e-13, "{:?}", fit.error);
        assert!(
            fit.error[1] > 1e-5 && fit.error[1] < 1e-2,
            "{:?}",
            fit.error
        );
        let mut m = vec![0.0; fit.basis.len()];
        let mut out = [0.0; 2];
        let z = [0.1, -0.4, 0.5, 0.3];
        fit.evaluate(&z, &mut m, &mut out);
        assert!((out[0] - cubic(&z)).abs() < 1e-13);
    }
}
