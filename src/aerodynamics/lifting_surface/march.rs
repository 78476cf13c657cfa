//! The downstream march of the Mach box method: φ box by box, row by row.
//!
//! The potential at the centre of box (i, j) is the sum over the boxes in its forward Mach
//! cone (and their images in the wall, columns −1 − j′),
//!
//! φ_ij = Σ_{ℓ ≥ 0} Σ_{j′} [C(ℓ, j − j′) + C(ℓ, j + j′ + 1)] s_{i−ℓ, j′},
//!
//! with s the box source strength (normalised downwash w/U, or the unknown upwash of a
//! diaphragm or wake box) and C the influence coefficients ([`super::influence`]). No box of
//! a row lies in the forward cone of another box of the same row, so each unknown follows
//! explicitly from its own condition, with S the sum over the earlier rows:
//!
//! * wing and extension boxes (s known): φ = S + C(0,0) s;
//! * diaphragm boxes (φ = 0): s = −S/C(0,0);
//! * wake boxes (Δp = 2ρ(iωφ + Uφ_x) = 0): φ = φ_ref e^{−iω(x − x_ref)/U} with φ_ref at the
//!   last wing box of the strip, s = (φ − S)/C(0,0)
//!
//! (Pines, Dugundji & Neuringer 1955; Donato & Huhn 1968; NASTRAN CAERO3). All shapes are
//! marched at once: sources and potentials are stored box-major with the m shapes contiguous,
//! so every coefficient multiplies one contiguous vector of m complex numbers.
//!
//! The strip counterpart ([`march_strip`]) uses, on the same boxes and the same sources, the
//! 1-D kernel P(ℓ) of first-order piston theory along each column.

use super::box_grid::{BoxGrid, Source};
use super::influence::InfluenceTable;
use nalgebra::Complex;

type C64 = Complex<f64>;

/// acc += c · x, the shapes' vectors.
#[inline(always)]
fn axpy(acc: &mut [C64], c: C64, x: &[C64]) {
    for (a, v) in acc.iter_mut().zip(x) {
        a.re += c.re * v.re - c.im * v.im;
        a.im += c.re * v.im + c.im * v.re;
    }
}

/// Most shapes per register block of the cone sums: the partial sums of a block stay in
/// registers over the whole forward cone instead of going through memory at every source
/// box (a fin of up to 8 modes is marched in one pass over the cone, more in passes of 8).
const BLOCK: usize = 8;
// `march_3d` dispatches widths 1 … 8, one arm each
const _: () = assert!(BLOCK == 8);

/// The sum over the forward Mach cone of box (i, j) of the earlier rows' sources,
/// S_k = Σ_{ℓ ≥ 1} Σ_{j′} [C(ℓ, j − j′) + C(ℓ, j + j′ + 1)] s_{i−ℓ, j′, k}, for the `B`
/// shapes k0 … k0 + B − 1. Every shape's terms are added in the same order (ℓ, then j′,
/// ascending) whatever the block.
#[inline(always)]
fn cone_sum<const B: usize>(
    grid: &BoxGrid,
    table: &InfluenceTable,
    m: usize,
    sources: &[C64],
    (i, j): (usize, usize),
    k0: usize,
) -> [C64; B] {
    let cols = grid.cols();
    let mut acc = [C64::new(0.0, 0.0); B];
    for l in 1..=i {
        let ip = i - l;
        let (slo, shi) = grid.row_span[ip];
        let jlo = j.saturating_sub(l).max(slo);
        let jhi = (j + l + 1).min(shi);
        if jlo >= jhi {
            continue;
        }
        let crow = table.row(l);
        let base = ip * cols;
        for jp in jlo..jhi {
            let mut c = crow[j.abs_diff(jp)];
            let image = j + jp + 1;
            if image <= l {
                c += crow[image];
            }
            let start = (base + jp) * m + k0;
            axpy(&mut acc, c, &sources[start..start + B]);
        }
    }
    acc
}

/// 3-D march. `sources` holds the known sources (box-major, `m` per box) and zeros elsewhere;
/// on return it holds the solved diaphragm and wake sources too, and `phi` the potential φ/U
/// \[m\] at every box that has one. `acc` is scratch of length `m`.
pub(crate) fn march_3d(
    grid: &BoxGrid,
    table: &InfluenceTable,
    omega_over_u: f64,
    m: usize,
    sources: &mut [C64],
    phi: &mut [C64],
    acc: &mut [C64],
) {
    let (rows, cols) = (grid.rows(), grid.cols());
    let self_coefficient = table.row(0)[0];
    let inv_self = self_coefficient.inv();
    phi.fill(C64::new(0.0, 0.0));
    for i in 0..rows {
        let (lo, hi) = grid.row_span[i];
        for j in lo..hi {
            let b = i * cols + j;
            if !grid.classes()[b].has_potential() {
                continue;
            }
            // whole blocks, then the rest in one block of its own width
            let at = (i, j);
            let mut k0 = 0;
            while k0 < m {
                let width = (m - k0).min(BLOCK);
                let out = &mut acc[k0..k0 + width];
                match width {
                    8 => out.copy_from_slice(&cone_sum::<8>(grid, table, m, sources, at, k0)),
                    7 => out.copy_from_slice(&cone_sum::<7>(grid, table, m, sources, at, k0)),
                    6 => out.copy_from_slice(&cone_sum::<6>(grid, table, m, sources, at, k0)),
                    5 => out.copy_from_slice(&cone_sum::<5>(grid, table, m, sources, at, k0)),
                    4 => out.copy_from_slice(&cone_sum::<4>(grid, table, m, sources, at, k0)),
                    3 => out.copy_from_slice(&cone_sum::<3>(grid, table, m, sources, at, k0)),
                    2 => out.copy_from_slice(&cone_sum::<2>(grid, table, m, sources, at, k0)),
                    _ => out.copy_from_slice(&cone_sum::<1>(grid, table, m, sources, at, k0)),
                }
                k0 += width;
            }
            match grid.source[b] {
                Source::Known { .. } => {
                    for k in 0..m {
                        phi[b * m + k] = acc[k] + self_coefficient * sources[b * m + k];
                    }
                }
                Source::Diaphragm => {
                    for k in 0..m {
                        sources[b * m + k] = -acc[k] * inv_self;
                    }
                }
                Source::Wake { reference } => {
                    // φ_ref e^{−iω(x − x_ref)/U}; a strip without a wing box (a sliver of
                    // chord) has φ_ref = 0.
                    let phase = reference.map(|r| {
                        let dx = grid.box_centre(i, j).0 - grid.box_centre(r / cols, j).0;
                        (r, C64::from_polar(1.0, -omega_over_u * dx))
                    });
                    for k in 0..m {
                        let target = phase.map_or(C64::new(0.0, 0.0), |(r, e)| phi[r * m + k] * e);
                        sources[b * m + k] = (target - acc[k]) * inv_self;
                        phi[b * m + k] = target;
                    }
                }
                Source::None => unreachable!("a box with a potential has a source rule"),
            }
        }
    }
}

/// Strip march: φ_PT1/U at the φ nodes of every wing column, from the strip sources
/// (box-major, `m` per box), φ_ij = Σ_{i′ ≤ i} P(i − i′) s_{i′j}.
pub(crate) fn march_strip(
    grid: &BoxGrid,
    table: &InfluenceTable,
    m: usize,
    sources: &[C64],
    phi: &mut [C64],
) {
    let cols = grid.cols();
    phi.fill(C64::new(0.0, 0.0));
    for (j, nodes) in grid.nodes.iter().enumerate() {
        let first = (0..grid.rows())
            .find(|&i| grid.strip_source[i * cols + j] != Source::None)
            .unwrap_or(0);
        for &b in nodes {
            let i = b / cols;
            let p = &mut phi[b * m..(b + 1) * m];
            for ip in first..=i {
                let src = ip * cols + j;
                axpy(p, table.strip(i - ip), &sources[src * m..(src + 1) * m]);
            }
        }
    }
}
