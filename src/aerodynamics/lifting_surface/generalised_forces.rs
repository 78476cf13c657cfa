//! Generalised aerodynamic forces from the box potentials, by integration by parts along x
//! so that φ is never differentiated numerically.
//!
//! With Δp = 2ρ(iωφ + Uφ_x) (upper-surface potential φ of the lifting problem) and
//! φ = 0 on the leading edge (supersonic: no disturbance ahead; subsonic: the diaphragm),
//! ∫_LE^TE Φ φ_x dx = [Φ φ]_TE − ∫_LE^TE φ ∂_xΦ dx, hence per unit dynamic pressure
//! q∞ = ½ρU² and with φ̂ = φ/U \[m\], ω̄ = ω/U \[1/m\],
//!
//! Q_ij/q∞ = ∬ Φ_i Δp_j dA / q∞ = 4 [ ∬ (iω̄ Φ_i − ∂_xΦ_i) φ̂_j dA + ∫ Φ_i φ̂_j |_TE dy ]
//!
//! (spec lifting-surface.md; the device of the NASTRAN Mach box). The area integral uses the
//! quadrature points of [`super::box_grid`] (centroids of the wing part of every box, weight
//! its area), the edge integral the trailing-edge point of every wing column (weight Δy).
//! The strip counterpart Q_PT1 (Δp_PT1 = −(2ρU/β) w) is the same formula applied to
//! φ̂_PT1 = −(1/β)∫_0^x ŵ e^{−iω̄(x−ξ)} dξ marched on the same box sources and read at the same
//! points, so that the discretisation errors common to both cancel in Q_3D − Q_PT1.

use super::box_grid::{BoxGrid, QuadraturePoint, Source};
use nalgebra::{Complex, DMatrix};

type C64 = Complex<f64>;

/// Fills the box sources s = f (iω̄ h + ∂_x h) for every box with a known downwash, zero
/// elsewhere; `h`, `hx` are sample-major with `m` shapes per sample.
pub(crate) fn fill_sources(
    rules: &[Source],
    omega_over_u: f64,
    m: usize,
    h: &[f64],
    hx: &[f64],
    sources: &mut [C64],
) {
    for (b, rule) in rules.iter().enumerate() {
        let s = &mut sources[b * m..(b + 1) * m];
        match *rule {
            Source::Known { sample, factor } => {
                let (hs, hxs) = (
                    &h[sample * m..(sample + 1) * m],
                    &hx[sample * m..(sample + 1) * m],
                );
                for ((v, &hk), &dk) in s.iter_mut().zip(hs).zip(hxs) {
                    *v = C64::new(factor * dk, factor * omega_over_u * hk);
                }
            }
            _ => s.fill(C64::new(0.0, 0.0)),
        }
    }
}

/// φ̂ of all shapes at one quadrature point into `out`.
#[inline]
fn interpolate(q: &QuadraturePoint, m: usize, phi: &[C64], out: &mut [C64]) {
    let t = q.phi.t;
    let pb = &phi[q.phi.b * m..(q.phi.b + 1) * m];
    match q.phi.a {
        Some(a) => {
            let pa = &phi[a * m..(a + 1) * m];
            for k in 0..m {
                out[k] = pa[k] * (1.0 - t) + pb[k] * t;
            }
        }
        None => {
            for k in 0..m {
                out[k] = pb[k] * t;
            }
        }
    }
}

/// Q/q∞ \[m² × shape units\] from the potentials `phi` (box-major, `m` per box) into `q`
/// (m × m, row: weighting shape i, column: motion shape j). `z` is scratch of length `m`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn assemble(
    grid: &BoxGrid,
    omega_over_u: f64,
    m: usize,
    h: &[f64],
    hx: &[f64],
    phi: &[C64],
    z: &mut [C64],
    q: &mut DMatrix<C64>,
) {
    q.fill(C64::new(0.0, 0.0));
    for point in &grid.quadrature {
        interpolate(point, m, phi, z);
        let base = point.sample * m;
        for i in 0..m {
            let a = C64::new(-hx[base + i], omega_over_u * h[base + i]) * (4.0 * point.weight);
            for j in 0..m {
                q[(i, j)] += a * z[j];
            }
        }
    }
    for point in &grid.trailing_edge {
        interpolate(point, m, phi, z);
        let base = point.sample * m;
        for i in 0..m {
            let a = 4.0 * point.weight * h[base + i];
            for j in 0..m {
                q[(i, j)] += z[j] * a;
            }
        }
    }
}
