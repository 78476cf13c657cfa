//! Free-play limit cycles of a spindle-mounted fin by the describing function (mount.md;
//! Laurenson & Trn, "Flutter analysis of missile control surfaces containing structural
//! nonlinearities", AIAA J. 18(10), 1980; Tang & Dowell's free-play studies).
//!
//! In a harmonic oscillation of the relative rotation e = θ − δ with amplitude A > g the
//! dead-zone actuator acts, in its fundamental, as a linear spring of stiffness
//! k_eff(A) = k_θ · [`effective_stiffness_ratio`](A, g), rising from 0 at A = g to k_θ as
//! A → ∞. At a dynamic pressure q the fin with that spring has the growth rate
//! σ(q, A) = max Re λ of its linearised aeroelastic modes ([`FlutterAnalysis::at`]). A
//! limit cycle of amplitude A exists where σ(q, A) = 0: an oscillation of that amplitude
//! neither grows nor decays. It is stable when σ falls through zero as A grows (a larger
//! cycle decays back, a smaller one grows back), unstable when σ rises through zero.
//!
//! At one q the cycles are the zeros of σ over a geometric grid of A/g − 1, refined by
//! bisection ([`LcoSolver::cycles_at`]); over a range of q they form the branches
//! (amplitude against q) of [`lco_analysis`], linked from one q to the next by the nearest
//! amplitude of the same stability.
//!
//! Assumptions: the oscillation is centred on the gap (δ and the static hinge moment
//! small against k_θ g: the symmetric single-input describing function) and dominated by
//! one harmonic.

use crate::coupling::loads::correction::ModalCorrection;
use crate::coupling::model::actuator::effective_stiffness_ratio;
use crate::coupling::model::aeroelastic::AeroelasticModel;
use crate::coupling::stability::flutter::{FlutterAnalysis, FlutterParams};
use crate::coupling::stability::linearisation::StabilityError;
use std::fmt;

/// Settings of the describing-function analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LcoParams {
    /// The flutter-analysis settings (q range and sweep points, structural damping,
    /// temperature, δ) of the linearisations.
    pub flutter: FlutterParams,
    /// Amplitude samples, geometric in A/g − 1 from `min_excess` to `max_ratio` − 1.
    pub samples: usize,
    /// Smallest A/g − 1 sampled.
    pub min_excess: f64,
    /// Largest A/g sampled.
    pub max_ratio: f64,
    /// Bisection steps of each zero of σ (in ln(A/g − 1)).
    pub refinements: usize,
}

impl Default for LcoParams {
    fn default() -> Self {
        Self {
            flutter: FlutterParams::default(),
            samples: 40,
            min_excess: 1e-3,
            max_ratio: 100.0,
            refinements: 12,
        }
    }
}

/// Why there is no limit-cycle analysis.
#[derive(Clone, Debug, PartialEq)]
pub enum LcoError {
    /// The fin has no free-play (a clamped root, or a spindle with g = 0).
    NoFreeplay,
    /// A setting outside its range.
    Setting {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
    /// The linearisation at an amplitude failed.
    Stability {
        q: f64,
        amplitude: f64,
        error: StabilityError,
    },
}

impl fmt::Display for LcoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LcoError::NoFreeplay => write!(
                f,
                "limit-cycle analysis: the fin has no free-play (mount.kind = spindle with \
                 mount.freeplay > 0 is needed)"
            ),
            LcoError::Setting { name, value, range } => {
                write!(
                    f,
                    "limit-cycle analysis: {name} = {value} is outside {range}"
                )
            }
            LcoError::Stability {
                q,
                amplitude,
                error,
            } => write!(
                f,
                "limit-cycle analysis at q = {q:.1} Pa, amplitude {amplitude:.6e} rad: {error}"
            ),
        }
    }
}

impl std::error::Error for LcoError {}

/// One limit cycle: the amplitude A of θ − δ \[rad\] and its stability.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cycle {
    pub amplitude: f64,
    pub stable: bool,
}

/// A branch of limit cycles: their dynamic pressures \[Pa\], amplitudes \[rad\] and
/// stability.
#[derive(Clone, Debug, PartialEq)]
pub struct LcoBranch {
    pub q: Vec<f64>,
    pub amplitude_rad: Vec<f64>,
    pub stable: Vec<bool>,
}

/// The limit cycles of a fin at one (M, α) over a range of q.
#[derive(Clone, Debug, PartialEq)]
pub struct LcoAnalysis {
    /// The linear flutter q of the contact state (the spring k_θ; None: none in the range).
    pub q_flutter_contact: Option<f64>,
    /// The cycles at each q of the sweep.
    pub cycles: Vec<(f64, Vec<Cycle>)>,
    pub branches: Vec<LcoBranch>,
}

/// The describing-function analysis of one fin at (M, α): the growth rates σ(q, A).
pub struct LcoSolver<'a> {
    model: &'a AeroelasticModel,
    mach: f64,
    alpha: f64,
    correction: Option<&'a ModalCorrection>,
    params: LcoParams,
    stiffness: f64,
    freeplay: f64,
}

impl<'a> LcoSolver<'a> {
    /// The solver of `model` (a spindle with free-play) at Mach `mach`, incidence `alpha`
    /// \[rad\], with the lifting-surface correction at that Mach number if given.
    pub fn new(
        model: &'a AeroelasticModel,
        mach: f64,
        alpha: f64,
        correction: Option<&'a ModalCorrection>,
        params: LcoParams,
    ) -> Result<Self, LcoError> {
        let Some(mount) = model.mount.as_ref().filter(|m| m.actuator.has_freeplay()) else {
            return Err(LcoError::NoFreeplay);
        };
        if params.samples < 2 || params.samples > 10_000 {
            return Err(LcoError::Setting {
                name: "samples",
                value: params.samples as f64,
                range: "[2, 10000]",
            });
        }
        if !(params.min_excess > 0.0 && params.max_ratio > 1.0 + params.min_excess) {
            return Err(LcoError::Setting {
                name: "max_ratio",
                value: params.max_ratio,
                range: "(1 + min_excess, inf) with min_excess > 0",
            });
        }
        Ok(Self {
            model,
            mach,
            alpha,
            correction,
            params,
            stiffness: mount.actuator.stiffness,
            freeplay: mount.actuator.freeplay,
        })
    }

    /// The linear flutter q of the contact state (the spring k_θ) over the q range of the
    /// settings \[Pa\] (None: none in the range).
    pub fn contact_flutter(&self) -> Result<Option<f64>, LcoError> {
        FlutterAnalysis::new(
            self.model,
            self.mach,
            self.alpha,
            FlutterParams {
                actuator_stiffness: Some(self.stiffness),
                ..self.params.flutter
            },
        )
        .with_correction(self.correction)
        .run()
        .map(|r| r.q_flutter)
        .map_err(|error| LcoError::Stability {
            q: self.params.flutter.q_max,
            amplitude: f64::INFINITY,
            error,
        })
    }

    /// The growth rate σ = max Re λ [1/s] at q with the spring k_eff(A) (A = ∞: k_θ).
    pub fn growth(&self, q: f64, amplitude: f64) -> Result<f64, LcoError> {
        let ratio = if amplitude.is_infinite() {
            1.0
        } else {
            effective_stiffness_ratio(amplitude, self.freeplay)
        };
        let analysis = FlutterAnalysis::new(
            self.model,
            self.mach,
            self.alpha,
            FlutterParams {
                actuator_stiffness: Some(self.stiffness * ratio),
                ..self.params.flutter
            },
        )
        .with_correction(self.correction);
        let fail = |error| LcoError::Stability {
            q,
            amplitude,
            error,
        };
        let modes = analysis
            .at(q, &vec![0.0; self.model.mode_count()])
            .and_then(|lin| lin.modes())
            .map_err(fail)?;
        Ok(modes
            .iter()
            .map(|m| m.eigenvalue.re)
            .fold(f64::NEG_INFINITY, f64::max))
    }

    /// The limit cycles at q (module docs), by increasing amplitude.
    pub fn cycles_at(&self, q: f64) -> Result<Vec<Cycle>, LcoError> {
        let p = &self.params;
        let g = self.freeplay;
        let (lo, hi) = (p.min_excess.ln(), (p.max_ratio - 1.0).ln());
        let amplitude = |s: f64| g * (1.0 + s.exp());
        let mut cycles = Vec::new();
        let mut previous: Option<(f64, f64)> = None;
        for i in 0..p.samples {
            let s = lo + (hi - lo) * i as f64 / (p.samples - 1) as f64;
            let Some(sigma) = outside_validity(self.growth(q, amplitude(s)))? else {
                // no growth rate at this amplitude: no zero is bracketed across it
                previous = None;
                continue;
            };
            if let Some((s0, sigma0)) = previous {
                if (sigma0 > 0.0) != (sigma > 0.0) {
                    let (mut a, mut b) = (s0, s);
                    for _ in 0..p.refinements {
                        let m = 0.5 * (a + b);
                        let Some(sigma_m) = outside_validity(self.growth(q, amplitude(m)))? else {
                            break;
                        };
                        if (sigma_m > 0.0) == (sigma0 > 0.0) {
                            a = m;
                        } else {
                            b = m;
                        }
                    }
                    cycles.push(Cycle {
                        amplitude: amplitude(0.5 * (a + b)),
                        // σ falling through zero as A grows: stable
                        stable: sigma0 > 0.0,
                    });
                }
            }
            previous = Some((s, sigma));
        }
        Ok(cycles)
    }
}

/// The growth rate, or None where the linear system with k_eff(A) has no valid static
/// equilibrium: near A = g the effective spring k_eff → 0 cannot hold a static hinge
/// moment, the equilibrium with it turns the fin until the shock detaches or the flow
/// behind it is subsonic (or the aeroelastic stiffness is singular). The describing
/// function's zero-bias linearisation does not describe those amplitudes (the fin rests
/// against a stop there), so they are skipped rather than failing the analysis; any other
/// error is returned.
fn outside_validity(growth: Result<f64, LcoError>) -> Result<Option<f64>, LcoError> {
    use crate::coupling::equilibrium::EquilibriumError;
    match growth {
        Ok(sigma) => Ok(Some(sigma)),
        Err(LcoError::Stability {
            error:
                StabilityError::Equilibrium {
                    error:
                        EquilibriumError::Aerodynamics(_)
                        | EquilibriumError::Divergence { .. }
                        | EquilibriumError::SingularJacobian { .. },
                    ..
                },
            ..
        }) => Ok(None),
        Err(e) => Err(e),
    }
}

/// The largest stable amplitude among `cycles` (0 when none).
pub fn largest_stable(cycles: &[Cycle]) -> f64 {
    cycles
        .iter()
        .filter(|c| c.stable)
        .map(|c| c.amplitude)
        .fold(0.0, f64::max)
}

/// The describing-function limit-cycle analysis of `model` over the q sweep of
/// `params.flutter` (its `steps` points on [q_min, q_max], still air left out), with the
/// linear contact-state flutter q.
pub fn lco_analysis(
    model: &AeroelasticModel,
    mach: f64,
    alpha: f64,
    correction: Option<&ModalCorrection>,
    params: LcoParams,
) -> Result<LcoAnalysis, LcoError> {
    let solver = LcoSolver::new(model, mach, alpha, correction, params)?;
    let f = &params.flutter;
    let q_flutter_contact = solver.contact_flutter()?;
    let mut cycles = Vec::new();
    for i in 0..f.steps.max(2) {
        let q = f.q_min + (f.q_max - f.q_min) * i as f64 / (f.steps.max(2) - 1) as f64;
        if q > 0.0 {
            cycles.push((q, solver.cycles_at(q)?));
        }
    }
    Ok(LcoAnalysis {
        q_flutter_contact,
        branches: link(&cycles),
        cycles,
    })
}

/// Largest change of ln A from one q to the next within a branch.
const BRANCH_STEP: f64 = 0.2;

/// Branches from the cycles at successive q: each cycle continues the branch of the same
/// stability whose last amplitude (at the previous q) is nearest in ln A, within
/// [`BRANCH_STEP`], else starts one.
fn link(cycles: &[(f64, Vec<Cycle>)]) -> Vec<LcoBranch> {
    let mut branches: Vec<LcoBranch> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    for (q, at_q) in cycles {
        let mut next_open = Vec::new();
        let mut taken = vec![false; open.len()];
        for c in at_q {
            let best = open
                .iter()
                .enumerate()
                .filter(|(k, &b)| {
                    !taken[*k]
                        && branches[b].stable.last() == Some(&c.stable)
                        && distance(&branches[b], c) <= BRANCH_STEP
                })
                .min_by(|(_, &a), (_, &b)| {
                    distance(&branches[a], c).total_cmp(&distance(&branches[b], c))
                })
                .map(|(k, &b)| (k, b));
            let b = match best {
                Some((k, b)) => {
                    taken[k] = true;
                    b
                }
                None => {
                    branches.push(LcoBranch {
                        q: Vec::new(),
                        amplitude_rad: Vec::new(),
                        stable: Vec::new(),
                    });
                    branches.len() - 1
                }
            };
            branches[b].q.push(*q);
            branches[b].amplitude_rad.push(c.amplitude);
            branches[b].stable.push(c.stable);
            next_open.push(b);
        }
        open = next_open;
    }
    branches
}

/// |ln(A_last/A)| of a cycle from a branch's last amplitude.
fn distance(branch: &LcoBranch, c: &Cycle) -> f64 {
    branch
        .amplitude_rad
        .last()
        .map_or(f64::INFINITY, |a| (a / c.amplitude).ln().abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branches_link_by_stability_and_amplitude() {
        let c = |amplitude, stable| Cycle { amplitude, stable };
        let cycles = vec![
            (1.0, vec![c(0.010, true), c(0.020, false)]),
            (2.0, vec![c(0.011, true), c(0.019, false)]),
            (3.0, vec![c(0.012, true)]),
            (4.0, vec![c(0.013, true), c(0.030, true)]),
            (5.0, vec![c(0.020, true)]),
        ];
        let b = link(&cycles);
        assert_eq!(b.len(), 4);
        assert_eq!(b[0].q, vec![1.0, 2.0, 3.0, 4.0]);
        assert_eq!(b[1].amplitude_rad, vec![0.020, 0.019]);
        assert_eq!(b[2].q, vec![4.0]);
        // 0.013 → 0.020 is too far for one branch
        assert_eq!(b[3].q, vec![5.0]);
        assert_eq!(largest_stable(&cycles[3].1), 0.030);
    }
}
