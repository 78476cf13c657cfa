//! Two-dimensional shock-expansion theory along one surface of one streamwise strip
//! (physics.md §4.2; the dissertation §2.1.1 and §4.3.1; Anderson, *Modern Compressible
//! Flow*, §4.14).
//!
//! The surface z(x) between node stations is a chain of straight segments with slopes
//! φ_k = atan((z_{k+1} − z_k)/(x_{k+1} − x_k)). Marching from the leading edge, each
//! segment's flow follows from the previous one by a turn δ:
//!
//! * leading edge: δ_upper = φ_0 − α, δ_lower = α − φ_0;
//! * node k > 0: δ_upper = φ_k − φ_{k−1}, δ_lower = −(φ_k − φ_{k−1});
//!
//! δ ≥ 0: weak oblique shock ([`crate::aerodynamics::gas::oblique_shock`]); δ < 0: Prandtl–Meyer expansion
//! ([`crate::aerodynamics::gas::prandtl_meyer`]). A turn past the detachment angle or beyond ν_max is an
//! out-of-envelope condition reported with the strip, surface, node, local Mach number,
//! turn and limit. A blunt leading edge (zero bevel) is treated by its surface slope only;
//! the face itself carries no load.
//!
//! The march ([`march_slopes`], [`march_chains`]) works in the tangent form of the same
//! relations: slopes σ_k = tan φ_k, turns tan δ = (σ_k − σ_{k−1})/(1 + σ_k σ_{k−1}), the
//! Mach number carried with its cotangent s = √(M² − 1), the weak shock from tan δ
//! ([`weak_shock_from_tangent`]: Halley's iteration on the θ–β–M cubic) and the expansion
//! in s ([`expanded_mach_cotangent`]: a Taylor series for small turns, Newton's method on
//! a cancellation-free difference of ν for moderate ones). Small turns of either sign
//! (series parameter u ≤ 2e−3) go to the series of [`small_turn`] first: no iteration, no
//! transcendental function, one division (1/s carried in [`MarchState`]); where every chain
//! of [`march_chains`] turns by such a small turn the `f64` chains are evaluated together in
//! four lanes ([`small_turns`]), bit for bit the scalar result. [`turn_flow`] keeps the
//! angle form with the general relations as the reference; the two agree to ~1e−14 (tests).

use crate::aerodynamics::dual::Scalar;
use crate::aerodynamics::gas::free_stream::GAMMA;
use crate::aerodynamics::gas::oblique_shock::{
    detachment, weak_shock, weak_shock_from_tangent, ShockError,
};
use crate::aerodynamics::gas::prandtl_meyer::{
    expanded_mach_cotangent, expansion, PrandtlMeyerError,
};
use crate::aerodynamics::gas::small_turn::{small_turn, small_turns};
use std::fmt;

/// Side of the fin.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    /// +z side.
    Upper,
    /// −z side (windward at positive incidence).
    Lower,
}

impl fmt::Display for Surface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Surface::Upper => "upper",
            Surface::Lower => "lower",
        })
    }
}

/// Flow on one segment, as ratios to the free stream.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentFlow<T> {
    /// Local Mach number.
    pub mach: T,
    /// p / p∞.
    pub pressure_ratio: T,
    /// T / T∞.
    pub temperature_ratio: T,
}

/// The limit an out-of-envelope turn violates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnvelopeLimit {
    /// Compression beyond the detachment angle δ_max \[rad\].
    Detached { delta_max_rad: f64 },
    /// Expansion beyond the Prandtl–Meyer maximum ν_max \[rad\].
    MaximumTurn { nu_max_rad: f64 },
    /// Local Mach number not above 1.
    Subsonic,
    /// A NaN or infinite surface position (or, from the loads, velocity).
    NonFinite,
}

/// A turn the method cannot handle, located on the grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutOfEnvelope {
    /// Node line (0 at the root).
    pub strip: usize,
    pub surface: Surface,
    /// Chordwise node index of the turn (0 at the leading edge).
    pub node: usize,
    /// Local Mach number upstream of the turn.
    pub mach: f64,
    /// Turn δ \[rad\], positive into the flow.
    pub delta_rad: f64,
    pub limit: EnvelopeLimit,
}

impl fmt::Display for OutOfEnvelope {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "out of the shock-expansion envelope at strip {}, {} surface, node {}: local Mach {:.4}, turn {:.4} deg",
            self.strip,
            self.surface,
            self.node,
            self.mach,
            self.delta_rad.to_degrees()
        )?;
        match self.limit {
            EnvelopeLimit::Detached { delta_max_rad } => {
                write!(
                    f,
                    " exceeds the detachment angle {:.4} deg (shock detached)",
                    delta_max_rad.to_degrees()
                )
            }
            EnvelopeLimit::MaximumTurn { nu_max_rad } => {
                write!(
                    f,
                    " expands past the Prandtl-Meyer maximum nu_max = {:.4} deg",
                    nu_max_rad.to_degrees()
                )
            }
            EnvelopeLimit::Subsonic => write!(f, ": the local flow is not supersonic (M <= 1)"),
            EnvelopeLimit::NonFinite => write!(f, ": non-finite surface position or velocity"),
        }
    }
}

impl std::error::Error for OutOfEnvelope {}

/// Marches the surface with node stations `x` \[m\] and heights `z` \[m\] (n + 1 nodes) in a
/// free stream of Mach `mach_inf` at incidence `alpha` \[rad\]. Writes the n segment slopes
/// dz/dx = tan φ_k \[1\] to `slope` and the segment flows to `flow` ([`march_slopes`]).
/// Allocation-free.
#[allow(clippy::too_many_arguments)]
pub fn march<T: Scalar>(
    surface: Surface,
    strip: usize,
    mach_inf: f64,
    alpha: f64,
    x: &[f64],
    z: &[T],
    slope: &mut [T],
    flow: &mut [SegmentFlow<T>],
) -> Result<(), OutOfEnvelope> {
    for k in 0..x.len() - 1 {
        slope[k] = (z[k + 1] - z[k]) / (x[k + 1] - x[k]);
    }
    march_slopes(
        surface,
        strip,
        T::cst(mach_inf),
        T::cst(alpha.tan()),
        slope,
        flow,
    )
}

/// Marches one surface given its segment slopes σ_k = dz/dx = tan φ_k (leading edge
/// first) in a free stream of Mach `mach_inf` at incidence α (`tan_alpha` = tan α).
///
/// The turns are formed from tangents only, tan(φ_k − φ_{k−1}) = (σ_k − σ_{k−1})/
/// (1 + σ_k σ_{k−1}) with σ_{−1} = tan α, i.e. δ = atan2(±(σ_k − σ_{k−1}), 1 + σ_k σ_{k−1})
/// (upper +, lower −) — the same angle as the difference of the φ, without evaluating
/// them. Each turn goes to [`turn_from_tangents`]. `tan_alpha` = tan α is a `T` so that
/// dual numbers can carry ∂/∂α (the incidence enters the march only as σ_{−1}).
/// Allocation-free.
pub fn march_slopes<T: Scalar>(
    surface: Surface,
    strip: usize,
    mach_inf: T,
    tan_alpha: T,
    slope: &[T],
    flow: &mut [SegmentFlow<T>],
) -> Result<(), OutOfEnvelope> {
    let mut state = MarchState::free_stream_at(mach_inf);
    let mut previous = tan_alpha;
    for (k, (&sk, out)) in slope.iter().zip(flow.iter_mut()).enumerate() {
        let rise = sk - previous;
        let num = match surface {
            Surface::Upper => rise,
            Surface::Lower => -rise,
        };
        let den = sk * previous + 1.0;
        state = turn_from_tangents(state, num, den).map_err(|limit| OutOfEnvelope {
            strip,
            surface,
            node: k,
            mach: state.mach.re(),
            delta_rad: num.re().atan2(den.re()),
            limit,
        })?;
        *out = state.segment();
        previous = sk;
    }
    Ok(())
}

/// Largest number of surface marches [`march_chains`] interleaves.
pub const MAX_CHAINS: usize = 4;

/// Several independent surface marches at once: chain c (`c < chains.len()` ≤
/// [`MAX_CHAINS`]) is the surface `chains[c] = (strip, surface)` with slopes
/// `slope[c n..(c + 1) n]` and flows `flow[c n..(c + 1) n]`, n segments each.
///
/// Also writes the tangent of each geometric turn, tan(φ_k − φ_{k−1}) (surface
/// independent; NaN for a turn of 90° or more; k = 0: tan(φ_0 − α)) to `turn_tangent`.
///
/// The result is that of [`march_slopes`] on each chain, including which out-of-envelope
/// turn is reported (the first chain in the given order that fails, at its first failing
/// turn). The marches are interleaved turn by turn so that their dependency chains (each
/// turn needs the previous turn's Mach number: a latency-bound sequence of divisions and
/// square roots) overlap in the processor.
#[allow(clippy::too_many_arguments)]
pub fn march_chains<T: Scalar>(
    chains: &[(usize, Surface)],
    mach_inf: T,
    tan_alpha: T,
    n: usize,
    slope: &[T],
    flow: &mut [SegmentFlow<T>],
    turn_tangent: &mut [T],
) -> Result<(), OutOfEnvelope> {
    let count = chains.len();
    assert!(count <= MAX_CHAINS);
    let mut state = [MarchState::<T>::free_stream_at(mach_inf); MAX_CHAINS];
    let mut previous = [tan_alpha; MAX_CHAINS];
    let mut rise = [T::cst(0.0); MAX_CHAINS];
    let mut den = [T::cst(1.0); MAX_CHAINS];
    let mut tau = [T::cst(0.0); MAX_CHAINS];
    for k in 0..n {
        for c in 0..count {
            let sk = slope[c * n + k];
            rise[c] = sk - previous[c];
            den[c] = sk * previous[c] + 1.0;
            // tan(φ_k − φ_{k−1}) (NaN for turns of 90° or more)
            tau[c] = if den[c].re() > 0.0 {
                rise[c] / den[c]
            } else {
                T::cst(f64::NAN)
            };
            turn_tangent[c * n + k] = tau[c];
            previous[c] = sk;
        }
        if T::DIRECTIONS == 0 && small_turns_of_all(chains, &mut state, &rise, &tau) {
            for c in 0..count {
                flow[c * n + k] = state[c].segment();
            }
            continue;
        }
        for c in 0..count {
            let (num, tau) = match chains[c].1 {
                Surface::Upper => (rise[c], tau[c]),
                Surface::Lower => (-rise[c], -tau[c]),
            };
            let den = den[c];
            match turn_with_tangent(state[c], num, den, tau) {
                Ok(next) => state[c] = next,
                Err(limit) => {
                    // the canonical error: chain by chain, in order (the sequential
                    // marches repeat these turns bit for bit, so one of them fails)
                    for (c, &(strip, surface)) in chains.iter().enumerate() {
                        march_slopes(
                            surface,
                            strip,
                            mach_inf,
                            tan_alpha,
                            &slope[c * n..(c + 1) * n],
                            &mut flow[c * n..(c + 1) * n],
                        )?;
                    }
                    let (strip, surface) = chains[c];
                    return Err(OutOfEnvelope {
                        strip,
                        surface,
                        node: k,
                        mach: state[c].mach.re(),
                        delta_rad: num.re().atan2(den.re()),
                        limit,
                    });
                }
            }
            flow[c * n + k] = state[c].segment();
        }
    }
    Ok(())
}

/// The turns of all chains of [`march_chains`] at once where every one is a small turn
/// ([`small_turns`]; `f64` only, T = f64): updates `state` and returns true, or returns
/// false and leaves it. Each chain's result is bit for bit that of [`turn_with_tangent`] (a
/// zero turn keeps the state; unused lanes repeat chain 0).
#[inline]
fn small_turns_of_all<T: Scalar>(
    chains: &[(usize, Surface)],
    state: &mut [MarchState<T>; MAX_CHAINS],
    rise: &[T; MAX_CHAINS],
    tau: &[T; MAX_CHAINS],
) -> bool {
    let lane = |c: usize| if c < chains.len() { c } else { 0 };
    let signed = |c: usize| match chains[lane(c)].1 {
        Surface::Upper => tau[lane(c)].re(),
        Surface::Lower => -tau[lane(c)].re(),
    };
    let Some(turns) = small_turns(
        std::array::from_fn(|c| state[lane(c)].mach_cotangent.re()),
        std::array::from_fn(|c| state[lane(c)].inv_cotangent),
        std::array::from_fn(signed),
    ) else {
        return false;
    };
    for (c, turn) in turns.iter().enumerate().take(chains.len()) {
        if rise[c].re() != 0.0 {
            let s = &mut state[c];
            *s = MarchState {
                mach: T::cst(turn.mach),
                mach_cotangent: T::cst(turn.mach_cotangent),
                inv_cotangent: turn.inv_cotangent,
                pressure_ratio: s.pressure_ratio * turn.pressure_ratio,
                temperature_ratio: s.temperature_ratio * turn.temperature_ratio,
            };
        }
    }
    true
}

/// The flow state carried along a march: the segment flow and its Mach cotangent
/// s = √(M² − 1) (the variable of the marching relations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchState<T> {
    /// Local Mach number M.
    pub mach: T,
    /// s = √(M² − 1) = cot μ.
    pub mach_cotangent: T,
    /// 1/s (value only: its derivative follows from s).
    pub inv_cotangent: f64,
    /// p / p∞.
    pub pressure_ratio: T,
    /// T / T∞.
    pub temperature_ratio: T,
}

impl<T: Scalar> MarchState<T> {
    /// The free stream at Mach `mach` (> 1).
    pub fn free_stream(mach: f64) -> Self {
        Self::free_stream_at(T::cst(mach))
    }

    /// The free stream at Mach `mach` as a `T` (dual numbers carry ∂/∂M∞ through the
    /// march: the turns take their derivatives from the cotangent s = √(M² − 1), the
    /// f64 1/s only sets their series).
    pub fn free_stream_at(mach: T) -> Self {
        let s = ((mach - 1.0) * (mach + 1.0)).sqrt();
        Self {
            mach,
            mach_cotangent: s,
            inv_cotangent: 1.0 / s.re(),
            pressure_ratio: T::cst(1.0),
            temperature_ratio: T::cst(1.0),
        }
    }

    /// The segment flow of this state.
    #[inline]
    pub fn segment(&self) -> SegmentFlow<T> {
        SegmentFlow {
            mach: self.mach,
            pressure_ratio: self.pressure_ratio,
            temperature_ratio: self.temperature_ratio,
        }
    }
}

/// atan t, by its Maclaurin series t − t³/3 + t⁵/5 − t⁷/7 for |t| ≤ 1e−3 (remainder below
/// t⁹/9 ≤ 1.2e−28 relative) and `atan` beyond.
#[inline]
fn atan_of<T: Scalar>(t: T) -> T {
    let x = t.re();
    if x.abs() <= 1e-3 {
        let x2 = x * x;
        let value = x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 * (1.0 / 7.0))));
        t.chain(value, 1.0 / (1.0 + x2))
    } else {
        t.atan()
    }
}

/// Isentropic pressure ratio (T2/T1)^(γ/(γ−1)); for γ = 1.4 (exponent 7/2) as
/// (T2/T1)³ √(T2/T1).
#[inline]
fn isentropic_pressure_ratio<T: Scalar>(temperature_ratio: T, gamma: f64) -> T {
    if gamma == 1.4 {
        let t = temperature_ratio;
        t * t * t * t.sqrt()
    } else {
        temperature_ratio.powf(gamma / (gamma - 1.0))
    }
}

/// The flow after the turn δ = atan2(`num`, `den`) of `state` (den = 1 + σ_k σ_{k−1} > 0
/// for turns below 90°; num ≥ 0 compression). The marching counterpart of [`turn_flow`],
/// with the same full relations (agreement to rounding is a test):
///
/// * num = 0 (a constant zero turn): `state` unchanged;
/// * compression: [`weak_shock_from_tangent`] with τ = num/den (a turn of 90° or more is
///   detached; a subsonic downstream flow, possible just below detachment, is
///   [`EnvelopeLimit::Subsonic`], unlike [`turn_flow`] which returns it);
/// * expansion: h = atan(−num/den) (its series for small τ), s2 from
///   [`expanded_mach_cotangent`], M2 = √(1 + s2²),
///   T2/T1 = (1 + (γ−1)/2 M1²)/(1 + (γ−1)/2 M2²) with M² = 1 + s², p2/p1 = (T2/T1)^(γ/(γ−1)).
#[inline]
pub fn turn_from_tangents<T: Scalar>(
    state: MarchState<T>,
    num: T,
    den: T,
) -> Result<MarchState<T>, EnvelopeLimit> {
    let tau = if den.re() > 0.0 {
        num / den
    } else {
        T::cst(f64::NAN)
    };
    turn_with_tangent(state, num, den, tau)
}

/// [`turn_from_tangents`] with τ = num/den already formed (any value if den ≤ 0).
#[inline(always)]
fn turn_with_tangent<T: Scalar>(
    state: MarchState<T>,
    num: T,
    den: T,
    tau: T,
) -> Result<MarchState<T>, EnvelopeLimit> {
    let (y, x) = (num.re(), den.re());
    if !(y.is_finite() && x.is_finite()) {
        return Err(EnvelopeLimit::NonFinite);
    }
    let m1 = state.mach.re();
    if y == 0.0 && num.is_constant() {
        // exactly no turn (dτ = dnum/den = 0 as well)
        return if m1 >= 1.0 {
            Ok(state)
        } else {
            Err(EnvelopeLimit::Subsonic)
        };
    }
    if let Some(turn) = small_turn(state.mach_cotangent, state.inv_cotangent, tau) {
        // a small turn of a supersonic flow (compression or expansion): the series
        return Ok(MarchState {
            mach: turn.mach,
            mach_cotangent: turn.mach_cotangent,
            inv_cotangent: turn.inv_cotangent,
            pressure_ratio: state.pressure_ratio * turn.pressure_ratio,
            temperature_ratio: state.temperature_ratio * turn.temperature_ratio,
        });
    }
    if y >= 0.0 {
        if m1 <= 1.0 {
            return Err(EnvelopeLimit::Subsonic);
        }
        if x <= 0.0 {
            // a compression of 90° or more: beyond any detachment angle
            let delta_max_rad = detachment(m1, GAMMA).map_or(0.0, |d| d.delta_max_rad);
            return Err(EnvelopeLimit::Detached { delta_max_rad });
        }
        let jump =
            weak_shock_from_tangent(state.mach, state.mach_cotangent, tau, GAMMA).map_err(|e| {
                match e {
                    ShockError::Detached { delta_max_rad, .. } => {
                        EnvelopeLimit::Detached { delta_max_rad }
                    }
                    ShockError::SubsonicMach { .. } => EnvelopeLimit::Subsonic,
                    _ => EnvelopeLimit::NonFinite,
                }
            })?;
        if jump.mach.re().is_nan() || jump.mach.re() <= 1.0 {
            // a weak shock close to detachment leaves subsonic flow: outside the method
            // (physics.md §2: M > 1 everywhere)
            return Err(EnvelopeLimit::Subsonic);
        }
        Ok(MarchState {
            mach: jump.mach,
            mach_cotangent: jump.mach_cotangent,
            inv_cotangent: 1.0 / jump.mach_cotangent.re(),
            pressure_ratio: state.pressure_ratio * jump.pressure_ratio,
            temperature_ratio: state.temperature_ratio * jump.temperature_ratio,
        })
    } else {
        if m1 < 1.0 {
            return Err(EnvelopeLimit::Subsonic);
        }
        let turn = if x > 0.0 {
            atan_of(-tau)
        } else {
            (-num).atan2(den)
        };
        let s1 = state.mach_cotangent;
        let s2 = expanded_mach_cotangent(s1, turn, GAMMA).map_err(|e| match e {
            PrandtlMeyerError::BeyondMaximumTurn { nu_max_rad, .. } => {
                EnvelopeLimit::MaximumTurn { nu_max_rad }
            }
            PrandtlMeyerError::SubsonicMach { .. } => EnvelopeLimit::Subsonic,
            _ => EnvelopeLimit::NonFinite,
        })?;
        let g = 0.5 * (GAMMA - 1.0);
        // 1 + g M² = (1 + g) + g s²
        let temperature_ratio = (s1 * s1 * g + (1.0 + g)) / (s2 * s2 * g + (1.0 + g));
        Ok(MarchState {
            mach: (s2 * s2 + 1.0).sqrt(),
            mach_cotangent: s2,
            inv_cotangent: 1.0 / s2.re(),
            pressure_ratio: state.pressure_ratio
                * isentropic_pressure_ratio(temperature_ratio, GAMMA),
            temperature_ratio: state.temperature_ratio * temperature_ratio,
        })
    }
}

/// The flow after a turn δ (shock for δ ≥ 0, expansion for δ < 0) of `state`, by the
/// general relations [`weak_shock`] and [`expansion`] (the reference for
/// [`turn_from_tangents`]).
#[inline]
pub fn turn_flow<T: Scalar>(
    state: SegmentFlow<T>,
    delta: T,
) -> Result<SegmentFlow<T>, EnvelopeLimit> {
    if delta.re() >= 0.0 {
        match weak_shock(state.mach, delta, GAMMA) {
            Ok(s) => Ok(SegmentFlow {
                mach: s.mach,
                pressure_ratio: state.pressure_ratio * s.pressure_ratio,
                temperature_ratio: state.temperature_ratio * s.temperature_ratio,
            }),
            Err(ShockError::Detached { delta_max_rad, .. }) => {
                Err(EnvelopeLimit::Detached { delta_max_rad })
            }
            Err(ShockError::SubsonicMach { .. }) => Err(EnvelopeLimit::Subsonic),
            Err(_) => Err(EnvelopeLimit::NonFinite),
        }
    } else {
        match expansion(state.mach, -delta, GAMMA) {
            Ok(e) => Ok(SegmentFlow {
                mach: e.mach,
                pressure_ratio: state.pressure_ratio * e.pressure_ratio,
                temperature_ratio: state.temperature_ratio * e.temperature_ratio,
            }),
            Err(PrandtlMeyerError::BeyondMaximumTurn { nu_max_rad, .. }) => {
                Err(EnvelopeLimit::MaximumTurn { nu_max_rad })
            }
            Err(PrandtlMeyerError::SubsonicMach { .. }) => Err(EnvelopeLimit::Subsonic),
            Err(_) => Err(EnvelopeLimit::NonFinite),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::dual::Dual;

    fn state_of(m: f64) -> (MarchState<f64>, SegmentFlow<f64>) {
        (
            MarchState::free_stream(m),
            SegmentFlow {
                mach: m,
                pressure_ratio: 1.0,
                temperature_ratio: 1.0,
            },
        )
    }

    /// The marching turn (tangent form, series and Newton paths) agrees with the general
    /// relations of [`turn_flow`] to rounding, for compressions up to 0.99 δ_max (where
    /// the downstream flow stays supersonic) and
    /// expansions to 1 rad, 1.05 ≤ M1 ≤ 12; and so do the `Dual` derivatives.
    #[test]
    fn marching_turn_matches_general_relations() {
        let mut worst: f64 = 0.0;
        for &m in &[1.05, 1.2, 1.5, 2.0, 2.51, 3.5, 6.0, 12.0] {
            let dmax = detachment(m, GAMMA).unwrap().delta_max_rad;
            let (st, sf) = state_of(m);
            for k in 0..=40 {
                let magnitude = 1e-9 * 10f64.powf(f64::from(k) * 9.0 / 40.0); // to 1 rad
                for delta in [magnitude.min(0.99 * dmax), -magnitude] {
                    let reference = match turn_flow(sf, delta) {
                        Ok(r) => r,
                        Err(_) => continue, // beyond ν_max
                    };
                    if reference.mach <= 1.0 {
                        // subsonic behind a shock just below detachment: out of envelope
                        assert_eq!(
                            turn_from_tangents(st, delta.sin(), delta.cos()),
                            Err(EnvelopeLimit::Subsonic)
                        );
                        continue;
                    }
                    let fast = turn_from_tangents(st, delta.sin(), delta.cos()).unwrap();
                    for (x, y) in [
                        (reference.mach, fast.mach),
                        (reference.pressure_ratio, fast.pressure_ratio),
                        (reference.temperature_ratio, fast.temperature_ratio),
                    ] {
                        worst = worst.max((x / y - 1.0).abs());
                    }
                    let md = Dual::<2>::variable(m, 0);
                    let dd = Dual::<2>::variable(delta, 1);
                    let sfd = SegmentFlow {
                        mach: md,
                        pressure_ratio: Dual::cst(1.0),
                        temperature_ratio: Dual::cst(1.0),
                    };
                    let std = MarchState {
                        mach: md,
                        mach_cotangent: ((md - 1.0) * (md + 1.0)).sqrt(),
                        inv_cotangent: 1.0 / ((m - 1.0) * (m + 1.0)).sqrt(),
                        pressure_ratio: Dual::cst(1.0),
                        temperature_ratio: Dual::cst(1.0),
                    };
                    let r = turn_flow(sfd, dd).unwrap();
                    let f = turn_from_tangents(std, dd.sin(), dd.cos()).unwrap();
                    for (x, y) in [
                        (r.mach, f.mach),
                        (r.pressure_ratio, f.pressure_ratio),
                        (r.temperature_ratio, f.temperature_ratio),
                    ] {
                        for d in 0..2 {
                            let scale = x.eps[d].abs().max(1e-3 * x.re);
                            assert!(
                                (x.eps[d] - y.eps[d]).abs() <= 1e-9 * scale,
                                "M {m} delta {delta} d{d}: {} vs {}",
                                x.eps[d],
                                y.eps[d]
                            );
                        }
                    }
                }
            }
        }
        eprintln!("marching turn vs general relations: worst relative {worst:.1e}");
        assert!(worst <= 1e-13, "{worst}");
    }

    /// Between the sonic deflection (22.76° at M = 2) and detachment (22.97°) the weak shock
    /// leaves subsonic flow: the general relation returns it, the march reports it.
    #[test]
    fn subsonic_after_a_shock_is_out_of_envelope() {
        let (st, sf) = state_of(2.0);
        let delta = 22.9f64.to_radians();
        assert!(turn_flow(sf, delta).unwrap().mach < 1.0);
        assert_eq!(
            turn_from_tangents(st, delta.sin(), delta.cos()),
            Err(EnvelopeLimit::Subsonic)
        );
        assert!(
            turn_from_tangents(st, 22.6f64.to_radians().tan(), 1.0)
                .unwrap()
                .mach
                > 1.0
        );
    }

    /// A zero turn leaves the state exactly unchanged (f64 and constant duals); a zero turn
    /// with a derivative still carries it (the linear-theory slope dp/dδ = γM²/√(M²−1)).
    #[test]
    fn zero_turn() {
        let (st, _) = state_of(2.3);
        assert_eq!(turn_from_tangents(st, 0.0, 1.0).unwrap(), st);
        let std = MarchState::<Dual<1>>::free_stream(2.3);
        let f = turn_from_tangents(std, Dual::variable(0.0, 0), Dual::cst(1.0)).unwrap();
        assert_eq!(f.mach.re, 2.3);
        let slope = GAMMA * 2.3 * 2.3 / (2.3f64 * 2.3 - 1.0).sqrt();
        assert!((f.pressure_ratio.eps[0] - slope).abs() <= 1e-12 * slope);
    }

    /// The march of a profile equals the chain of [`turn_flow`] over the angle differences
    /// of its segments (the definition of physics.md §4.2), on both surfaces and at
    /// incidence; [`march_chains`] gives the same segment flows and turn tangents.
    #[test]
    fn march_is_the_chain_of_turns() {
        let x = [0.0, 0.004, 0.01, 0.02, 0.05, 0.08, 0.09, 0.1];
        let z_upper = [0.0, 3e-4, 7e-4, 1.0e-3, 1.05e-3, 1.0e-3, 5e-4, 0.0];
        let z_lower: Vec<f64> = z_upper.iter().map(|z| -0.8 * z).collect();
        let (m, alpha) = (2.2, 2f64.to_radians());
        let n = x.len() - 1;
        let mut slopes = vec![0.0; 2 * n];
        let mut flows = vec![state_of(m).1; 2 * n];
        for (c, (surface, z)) in [
            (Surface::Upper, &z_upper[..]),
            (Surface::Lower, &z_lower[..]),
        ]
        .into_iter()
        .enumerate()
        {
            let (slope, flow) = (
                &mut slopes[c * n..(c + 1) * n],
                &mut flows[c * n..(c + 1) * n],
            );
            march(surface, 3, m, alpha, &x, z, slope, flow).unwrap();
            let mut state = state_of(m).1;
            let mut previous = alpha;
            for k in 0..n {
                let phi = ((z[k + 1] - z[k]) / (x[k + 1] - x[k])).atan();
                let delta = match surface {
                    Surface::Upper => phi - previous,
                    Surface::Lower => previous - phi,
                };
                state = turn_flow(state, delta).unwrap();
                for (a, b) in [
                    (state.mach, flow[k].mach),
                    (state.pressure_ratio, flow[k].pressure_ratio),
                    (state.temperature_ratio, flow[k].temperature_ratio),
                ] {
                    assert!((a / b - 1.0).abs() <= 1e-13, "{surface} k {k}: {a} vs {b}");
                }
                assert!((slope[k] - phi.tan()).abs() <= 1e-15);
                previous = phi;
            }
        }
        let chains = [(3, Surface::Upper), (3, Surface::Lower)];
        let mut flows2 = vec![state_of(1.5).1; 2 * n];
        let mut turns = vec![0.0; 2 * n];
        march_chains(&chains, m, alpha.tan(), n, &slopes, &mut flows2, &mut turns).unwrap();
        assert_eq!(flows, flows2);
        for c in 0..2 {
            for k in 1..n {
                let (a, b) = (slopes[c * n + k - 1], slopes[c * n + k]);
                let exact = (b.atan() - a.atan()).tan();
                assert!((turns[c * n + k] - exact).abs() <= 1e-15);
            }
        }
    }

    /// Out of the envelope, [`march_chains`] reports what the sequential marches report
    /// first (the first failing chain in order, at its first failing turn).
    #[test]
    fn interleaved_marches_report_the_canonical_error() {
        let n = 3;
        // chain 0 fails at node 2 (a 30° compression), chain 1 at node 0 (detached LE)
        let slopes = [0.0, 0.0, 0.6, /* chain 1 */ -0.5, 0.0, 0.0];
        let chains = [(7, Surface::Upper), (7, Surface::Lower)];
        let mut flow = vec![state_of(2.0).1; 2 * n];
        let mut turns = vec![0.0; 2 * n];
        let err = march_chains(&chains, 2.0, 0.0, n, &slopes, &mut flow, &mut turns).unwrap_err();
        assert_eq!((err.strip, err.surface, err.node), (7, Surface::Upper, 2));
        assert!(matches!(err.limit, EnvelopeLimit::Detached { .. }));
        assert!((err.delta_rad - 0.6f64.atan()).abs() < 1e-15);
        // with chain 0 healthy, chain 1's leading-edge failure
        let slopes = [0.0, 0.0, 0.1, -0.5, 0.0, 0.0];
        let err = march_chains(&chains, 2.0, 0.0, n, &slopes, &mut flow, &mut turns).unwrap_err();
        assert_eq!((err.strip, err.surface, err.node), (7, Surface::Lower, 0));
        // non-finite geometry
        let slopes = [0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0];
        let err = march_chains(&chains, 2.0, 0.0, n, &slopes, &mut flow, &mut turns).unwrap_err();
        assert_eq!(err.limit, EnvelopeLimit::NonFinite);
        assert_eq!(err.node, 1);
    }
}
