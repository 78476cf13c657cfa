//! Steps split at free-play contacts: a Newmark step of a spindle fin is divided where the
//! pitch θ crosses a contact boundary |θ − δ| = g of the actuator's dead zone, so that every
//! part has one smooth force law (mount.md; the kink inside a step would otherwise cost
//! the scheme its second order and add energy). Generic over the stepper
//! ([`SplitStep`]: the modal and the full-order steppers implement it).

use crate::coupling::marching::newmark::{State, StepError, BETA_N};
use crate::coupling::model::actuator::{crossing_fraction, Contact, DeadZone};

/// Most parts one step is split into at free-play contacts.
pub(super) const MAX_SPLITS: usize = 4;

/// Accuracy, relative to the free-play half-width g, to which a part of a step split at a
/// free-play contact ends on the contact boundary (the energy a kink left inside a step
/// adds is of the order of k_θ times the square of the overshoot: negligible at this).
const CONTACT_TOLERANCE: f64 = 1e-10;

/// Most evaluations of a part's end while its length is corrected to end on a contact
/// boundary.
const CROSSING_ITERATIONS: usize = 12;

/// The pitch DOF of a state: angle θ \[rad\], rate θ̇ \[rad/s\], acceleration θ̈ \[rad/s²\].
#[derive(Clone, Copy, Debug)]
pub(super) struct Pitch {
    pub(super) angle: f64,
    pub(super) rate: f64,
    pub(super) acceleration: f64,
}

/// A Newmark stepper whose steps [`step_with_contacts`] splits at free-play contacts.
pub(super) trait SplitStep {
    /// What a step returns besides its iteration count (the resultants).
    type Loads;
    /// The pitch DOF of `state`.
    fn pitch(&self, state: &State) -> Pitch;
    /// One step of `h` from `state` into `state` (`split`: a part of the stepper's Δt);
    /// the iteration count and the loads.
    fn advance(
        &mut self,
        state: &mut State,
        h: f64,
        split: bool,
    ) -> Result<(usize, Self::Loads), StepError>;
    /// The pitch at the end of a step of `h` from `state` without a load evaluation (the
    /// stepper's linear predictor), or None if it has none.
    fn predict(&mut self, state: &State, h: f64, split: bool) -> Option<Pitch>;
}

/// d(θ⁺ − δ)/dτ of a part of length τ h ending at `end`, from `start`: the Newmark
/// displacement θ⁺(h) = θ + h θ̇ + h² [(½ − β) θ̈ + β θ̈⁺(h)] differentiated in h with
/// dθ̈⁺/dh ≈ (θ̈⁺ − θ̈)/h, at the part's length τ h: h [θ̇ + τ h ((1 − 3β) θ̈ + 3β θ̈⁺)].
/// The slope of the first correction only: near a contact θ̈⁺ depends on τ through the
/// actuator force and the implicit step, so this (like θ̇⁺ h alone) misses the slope by a
/// few per cent, and corrections by it alone contract only linearly (by ~1/30 each on the
/// ATM spindle's limit cycle); [`locate`] continues with secants.
fn part_slope(start: Pitch, end: Pitch, part: f64, h: f64) -> f64 {
    let b = BETA_N;
    let length = part * h;
    h * (start.rate + length * ((1.0 - 3.0 * b) * start.acceleration + 3.0 * b * end.acceleration))
}

/// Secant iteration on the fraction τ of `h` at which the pitch `end(τ)` of a part from
/// `start` reaches `level` (e = θ − δ), safeguarded by bisection in (0, 1), until it lies
/// within `tolerance` of it or after [`CROSSING_ITERATIONS`] evaluations. The slope of the
/// first correction is `slope` if given (a secant of an earlier search) or [`part_slope`],
/// of the later ones the secant of the last two evaluations. Returns the τ of the last
/// evaluation of `end` and the last slope.
fn locate<E>(
    start: Pitch,
    (delta, level, tolerance): (f64, f64, f64),
    h: f64,
    (mut tau, mut slope): (f64, Option<f64>),
    mut end: impl FnMut(f64) -> Result<Pitch, E>,
) -> Result<(f64, Option<f64>), E> {
    let f0 = start.angle - delta - level;
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut previous: Option<(f64, f64)> = None;
    for it in 1..=CROSSING_ITERATIONS {
        let p = end(tau)?;
        let f = p.angle - delta - level;
        if f.abs() <= tolerance || it == CROSSING_ITERATIONS {
            break;
        }
        if (f > 0.0) == (f0 > 0.0) {
            lo = tau;
        } else {
            hi = tau;
        }
        let secant = match previous {
            Some((t, g)) if t != tau && g != f => (f - g) / (tau - t),
            _ => slope.unwrap_or_else(|| part_slope(start, p, tau, h)),
        };
        slope = Some(secant);
        previous = Some((tau, f));
        tau -= f / secant;
        if !(tau > lo && tau < hi) {
            tau = 0.5 * (lo + hi);
        }
    }
    Ok((tau, slope))
}

/// One step of `dt` by `stepper`, split where the pitch θ crosses a contact boundary
/// |θ − δ| = g of the dead zone `zone`, so that every part has one smooth force law, up to
/// [`MAX_SPLITS`] parts. For each part the stepper's linear predictor (no load evaluation)
/// tells first where the part ends: if in another contact state than it starts, the
/// crossing is located on the predictor ([`crossing_fraction`] on the cubic Hermite
/// interpolant of (θ, θ̇), then secants, [`locate`]) and the part is stepped to it;
/// otherwise the part is stepped whole, and if its end lies in another contact state after
/// all (or the stepper has no predictor) it is redone up to the crossing, located from the
/// step's end. Either way the part that ends on the boundary is corrected by secants on
/// its length (the first with the predictor's last secant) until its end lies on the
/// boundary to [`CONTACT_TOLERANCE`] × g: one or two parts where the predictor misses the
/// step's end by the nonlinear remainder (1e−9 … 1e−7 g on the ATM spindle). A start on a
/// boundary counts as the state it moves into. `saved` is scratch. On error `state` is
/// undefined (the caller's copy is unchanged:
/// [`crate::coupling::simulation::Simulation::advance`] is transactional).
pub(super) fn step_with_contacts<S: SplitStep>(
    zone: DeadZone,
    delta: f64,
    dt: f64,
    state: &mut State,
    saved: &mut State,
    stepper: &mut S,
) -> Result<(usize, S::Loads), StepError> {
    let copy = |to: &mut State, from: &State| {
        to.u.copy_from_slice(&from.u);
        to.v.copy_from_slice(&from.v);
        to.a.copy_from_slice(&from.a);
        to.lag.copy_from_slice(&from.lag);
    };
    if saved.u.len() != state.u.len() || saved.lag.len() != state.lag.len() {
        *saved = state.clone();
    }
    let g = zone.freeplay;
    let tolerance = CONTACT_TOLERANCE * g;
    // the boundary between the contact states c0 and c1 that a part from c0 meets first
    let boundary = |c0: Contact, c1: Contact| match (c0, c1) {
        (Contact::Positive, _) => g,
        (Contact::Negative, _) => -g,
        (Contact::Gap, Contact::Positive) => g,
        (Contact::Gap, _) => -g,
    };
    let mut remaining = dt;
    let mut total = 0;
    for part in 0..MAX_SPLITS {
        copy(saved, state);
        let split = remaining != dt;
        let start = stepper.pitch(saved);
        // a start on a boundary is in the state it moves into
        let c0 = zone.contact(start.angle - delta + 2.0 * tolerance * start.rate.signum());
        let last = part + 1 == MAX_SPLITS;
        let ends_in = |p: Pitch| zone.contact(p.angle - delta);
        let hermite = |end: Pitch, level: f64| {
            crossing_fraction(
                (start.angle, start.rate),
                (end.angle, end.rate),
                remaining,
                delta,
                level,
            )
        };
        // where the predictor puts the crossing, if it sees one
        let predicted = match stepper.predict(saved, remaining, split) {
            Some(end) if !last && ends_in(end) != c0 => {
                let level = boundary(c0, ends_in(end));
                match hermite(end, level) {
                    Some(tau) => locate(
                        start,
                        (delta, level, tolerance),
                        remaining,
                        (tau, None),
                        |tau| stepper.predict(saved, tau * remaining, true).ok_or(()),
                    )
                    .ok()
                    .map(|crossing| (level, crossing)),
                    None => None,
                }
            }
            _ => None,
        };
        let (level, crossing) = match predicted {
            Some(crossing) => crossing,
            None => {
                let (it, r) = stepper.advance(state, remaining, split)?;
                total += it;
                let end = stepper.pitch(state);
                let c1 = ends_in(end);
                if c1 == c0 || last {
                    return Ok((total, r));
                }
                let level = boundary(c0, c1);
                let Some(tau) = hermite(end, level) else {
                    return Ok((total, r));
                };
                (level, (tau, None))
            }
        };
        let (tau, _) = locate(
            start,
            (delta, level, tolerance),
            remaining,
            crossing,
            |tau| {
                copy(state, saved);
                let (it, _) = stepper.advance(state, tau * remaining, true)?;
                total += it;
                Ok(stepper.pitch(state))
            },
        )?;
        remaining -= tau * remaining;
    }
    stepper
        .advance(state, remaining, true)
        .map(|(it, r)| (total + it, r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::marching::newmark::kinematics;

    /// Stiffness k₀ of the spring that acts in the gap too \[1/s²\].
    const SPRING: f64 = 100.0;

    /// A unit-inertia oscillator on a spring and a dead-zone spring, θ̈ + k₀ θ + k D(θ) = 0
    /// (the aerodynamic stiffness and the actuator of a fin), stepped exactly
    /// by average-acceleration Newmark (the implicit equation is piecewise linear: the
    /// contact state of the end point is the one consistent with its own force law).
    /// The predictor is the step with its end displaced by `predictor_error` × h² (as the
    /// modal stepper's linear predictor misses the converged step by the nonlinear
    /// remainder); `None`: a stepper without a predictor.
    struct DeadZoneOscillator {
        zone: DeadZone,
        predictor_error: Option<f64>,
        advances: usize,
    }

    impl DeadZoneOscillator {
        fn end(&self, s: &State, h: f64) -> (f64, f64, f64) {
            let (u, v, a) = (s.u[0], s.v[0], s.a[0]);
            let tilde = u + h * v + (0.5 - BETA_N) * h * h * a;
            let b = BETA_N * h * h;
            let (k0, k, g) = (SPRING, self.zone.stiffness, self.zone.freeplay);
            let contact = |shift: f64| -(k0 * tilde + k * (tilde - shift)) / (1.0 + (k0 + k) * b);
            let a_new = [-k0 * tilde / (1.0 + k0 * b), contact(g), contact(-g)]
                .into_iter()
                .find(|&a_new| {
                    let e = tilde + b * a_new;
                    let force = k0 * e + k * self.zone.deflection(e);
                    (a_new + force).abs() <= 1e-12 * (1.0 + a_new.abs())
                })
                .expect("a consistent contact state");
            let (u_new, v_new) = kinematics(h, u, v, a, a_new);
            (u_new, v_new, a_new)
        }
    }

    impl SplitStep for DeadZoneOscillator {
        type Loads = ();

        fn pitch(&self, s: &State) -> Pitch {
            Pitch {
                angle: s.u[0],
                rate: s.v[0],
                acceleration: s.a[0],
            }
        }

        fn advance(&mut self, s: &mut State, h: f64, _: bool) -> Result<(usize, ()), StepError> {
            self.advances += 1;
            (s.u[0], s.v[0], s.a[0]) = self.end(s, h);
            Ok((1, ()))
        }

        fn predict(&mut self, s: &State, h: f64, _: bool) -> Option<Pitch> {
            let error = self.predictor_error?;
            let (angle, rate, acceleration) = self.end(s, h);
            Some(Pitch {
                angle: angle + error * h * h,
                rate,
                acceleration,
            })
        }
    }

    /// Marches the oscillator from θ = 0, θ̇ = 1 through `steps` steps of `dt`; the
    /// final (θ, θ̇) and the step count.
    fn march(predictor_error: Option<f64>, dt: f64, steps: usize) -> ((f64, f64), usize) {
        let zone = DeadZone {
            stiffness: 400.0,
            freeplay: 0.01,
        };
        let mut osc = DeadZoneOscillator {
            zone,
            predictor_error,
            advances: 0,
        };
        let mut state = State::zeros(1);
        state.v[0] = 1.0;
        let mut saved = State::zeros(1);
        for _ in 0..steps {
            step_with_contacts(zone, 0.0, dt, &mut state, &mut saved, &mut osc).expect("step");
        }
        ((state.u[0], state.v[0]), osc.advances)
    }

    #[test]
    fn part_slope_is_exact_for_constant_acceleration() {
        // θ(t) = θ0 + θ̇ t + a t²/2: dθ/dτ at t = τ h is h (θ̇ + a τ h)
        let p = Pitch {
            angle: 0.3,
            rate: -2.0,
            acceleration: 7.0,
        };
        let (tau, h) = (0.4, 1e-3);
        let expected = h * (p.rate + p.acceleration * tau * h);
        assert!((part_slope(p, p, tau, h) - expected).abs() <= 1e-15 * expected.abs());
    }

    #[test]
    fn locate_reaches_the_level_superlinearly() {
        // a cubic end point: the first correction by the analytic slope, the rest secants
        let start = Pitch {
            angle: 0.0,
            rate: 1.0,
            acceleration: 0.0,
        };
        let h = 1.0;
        let mut evaluations = 0;
        let tau = locate(start, (0.0, 0.3, 1e-12), h, (0.35, None), |tau: f64| {
            evaluations += 1;
            Ok::<_, ()>(Pitch {
                angle: tau + 0.2 * tau.powi(3),
                rate: 1.0 + 0.6 * tau * tau,
                acceleration: 1.2 * tau,
            })
        })
        .expect("located")
        .0;
        let f = tau + 0.2 * tau.powi(3) - 0.3;
        // from 0.055 off: secant errors 2.5e−3, 4.5e−5, 3.7e−8, 5e−13 (a fixed slope as
        // far off as the first would contract by ~0.03 per step and need 8)
        assert!(f.abs() <= 1e-12, "f = {f:e}");
        assert!(evaluations <= 5, "{evaluations} evaluations");
    }

    #[test]
    fn the_predictor_saves_steps_and_keeps_the_answer() {
        // 0.5 s of an oscillation through the gap and into both contacts (k₀ = 100,
        // k = 400, g = 0.01, θ̇(0) = 1: amplitude 0.053 rad): with an exact predictor, with one that misses by
        // 1e−3 h² rad (5e−5 of the contact accelerations; the step corrects it) and
        // without one, the same end state to the contact tolerance, and fewer steps with
        // a predictor
        let (dt, steps) = (2e-3, 250);
        let (without, n_without) = march(None, dt, steps);
        let mut counts = Vec::new();
        for error in [0.0, 1e-3] {
            let (with, n_with) = march(Some(error), dt, steps);
            assert!(
                (with.0 - without.0).abs() <= 1e-11 && (with.1 - without.1).abs() <= 1e-9,
                "{with:?} vs {without:?}"
            );
            assert!(n_with < n_without, "{n_with} vs {n_without} steps");
            counts.push(n_with);
        }
        // the contacts were met, and the inexact predictor cost steps
        assert!(n_without > steps + 5, "{n_without}");
        assert!(counts[1] > counts[0], "{counts:?}");
    }
}
