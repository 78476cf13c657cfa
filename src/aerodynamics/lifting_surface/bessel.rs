//! Bessel functions of the first kind J_n(z), integer orders 0..N at one real argument, by
//! Miller's backward recurrence (Abramowitz & Stegun 1964, §9.12; Press et al., *Numerical
//! Recipes*, §6.5).
//!
//! The recurrence J_{n−1}(z) = (2n/z) J_n(z) − J_{n+1}(z) is unstable upwards for n > z but
//! stable downwards: it is started at an order n_s well above both N and z with
//! J_{n_s+1} = 0, J_{n_s} = 1, run down to J_0, and normalised by the Neumann identity
//! 1 = J_0(z) + 2 Σ_{k≥1} J_{2k}(z). Negative arguments use J_n(−z) = (−1)ⁿ J_n(z).
//! The lifting-surface kernel needs the even orders J_{2n}(k̄_M x̄) of the series
//! cos(z cos θ) = J_0(z) + 2 Σ_{n≥1} (−1)ⁿ J_{2n}(z) cos 2nθ (A&S 9.1.44).
//!
//! # Why not puruspe (`docs/numerics.md`)
//!
//! puruspe 0.4's `Jn(n, z)` runs a recurrence of its own for each order. Against mpmath at
//! every order the Mach box takes at 48 arguments from 0.01 to 100 (3032 values,
//! `tests/numerics/bessel_reference.txt`), the largest absolute error is 4.5e−16 here and
//! 1.4e−15 there; all 3032 values take 52 µs here, one recurrence per argument, and 1.10 ms
//! there, one call per order (`cargo bench --bench numerics`, `bessel/*`). This module is
//! kept.

/// Fills `out[n] = J_n(z)` for n = 0..out.len().
pub fn bessel_j_orders(z: f64, out: &mut [f64]) {
    if out.is_empty() {
        return;
    }
    out.fill(0.0);
    let a = z.abs();
    if a == 0.0 {
        out[0] = 1.0;
        return;
    }
    let n_max = out.len() - 1;
    let n_big = n_max.max(a.ceil() as usize) + 10;
    // Start order: enough above max(N, z) for full double precision (NR bessj, ACC = 160).
    let start = 2 * ((n_big + ((160 * n_big) as f64).sqrt() as usize) / 2);
    const BIG: f64 = 1e250;
    let inv = 2.0 / a;
    let (mut j_next, mut j) = (0.0, 1.0); // J_{n+1}, J_n at n = start
    let mut sum = 0.0; // 2 Σ J_{2k}, k ≥ 1
    for n in (1..=start).rev() {
        if n <= n_max {
            out[n] = j;
        }
        if n % 2 == 0 {
            sum += 2.0 * j;
        }
        let j_prev = n as f64 * inv * j - j_next;
        j_next = j;
        j = j_prev;
        if j.abs() > BIG {
            j /= BIG;
            j_next /= BIG;
            sum /= BIG;
            for v in out.iter_mut().skip(n.min(n_max + 1)) {
                *v /= BIG;
            }
        }
    }
    out[0] = j;
    let norm = 1.0 / (j + sum);
    for v in out.iter_mut() {
        *v *= norm;
    }
    if z < 0.0 {
        for v in out.iter_mut().skip(1).step_by(2) {
            *v = -*v;
        }
    }
}

/// Highest order needed so that J_n(z) < 1e-17 for n beyond it, for 0 ≤ z ≤ `z_max`
/// (J_n(z) falls off like exp(−(n − z)^{3/2}) past the turning point n = z).
pub fn order_for_full_precision(z_max: f64) -> usize {
    let z = z_max.abs();
    (z + 14.0 * (z + 1.0).cbrt() + 4.0).ceil() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: mpmath 1.3 besselj at 30 digits; (z, [J0, J1, J2, J5, J10]).
    #[allow(clippy::excessive_precision)]
    const TABLE: [(f64, [f64; 5]); 6] = [
        (
            0.1,
            [
                0.997501562066040032,
                0.049937526036242000321,
                0.001248958658799918984,
                2.6030817909644415564e-9,
                2.690532895434217073e-20,
            ],
        ),
        (
            1.0,
            [
                0.76519768655796655145,
                0.44005058574493351596,
                0.11490348493190048047,
                0.00024975773021123443138,
                2.630615123687453207e-10,
            ],
        ),
        (
            2.5,
            [
                -0.048383776468197996327,
                0.49709410246427403801,
                0.44605905843961722674,
                0.019501625134503219886,
                2.2247284173983832948e-6,
            ],
        ),
        (
            5.0,
            [
                -0.17759677131433830435,
                -0.32757913759146522204,
                0.046565116277752215532,
                0.26114054612017009005,
                0.0014678026473104741311,
            ],
        ),
        (
            10.0,
            [
                -0.2459357644513483352,
                0.04347274616886143667,
                0.25463031368512062253,
                -0.23406152818679364044,
                0.2074861066333588577,
            ],
        ),
        (
            20.0,
            [
                0.16702466434058315473,
                0.066833124175850045579,
                -0.16034135192299815017,
                0.15116976798239497461,
                0.18648255802394508321,
            ],
        ),
    ];

    #[test]
    fn against_extended_precision_values() {
        let mut j = vec![0.0; 11];
        let mut worst: f64 = 0.0;
        for (z, refs) in TABLE {
            bessel_j_orders(z, &mut j);
            for (k, &n) in [0usize, 1, 2, 5, 10].iter().enumerate() {
                // absolute error, relative to max(|J|, 1e-3) (J passes through zero)
                let err = (j[n] - refs[k]).abs() / refs[k].abs().max(1e-3);
                worst = worst.max(err);
                assert!(err < 1e-13, "J_{n}({z}) = {} vs {}", j[n], refs[k]);
            }
        }
        println!(
            "Bessel J_n vs mpmath (orders 0,1,2,5,10; z 0.1–20): worst scaled error {worst:.2e}"
        );
    }

    #[test]
    fn small_and_negative_arguments() {
        let mut j = vec![0.0; 6];
        bessel_j_orders(0.0, &mut j);
        assert_eq!(j, vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        // Leading terms of the series J_n(z) ≈ (z/2)^n/n! at z = 1e-6 (J_0 = 1 − z²/4).
        bessel_j_orders(1e-6, &mut j);
        assert!((j[0] - (1.0 - 2.5e-13)).abs() < 1e-15);
        assert!((j[1] / 5e-7 - 1.0).abs() < 1e-10);
        assert!((j[4] / (5e-7f64.powi(4) / 24.0) - 1.0).abs() < 1e-10);
        let mut jm = vec![0.0; 6];
        bessel_j_orders(-2.5, &mut jm);
        bessel_j_orders(2.5, &mut j);
        for n in 0..6 {
            let s = if n % 2 == 0 { 1.0 } else { -1.0 };
            assert_eq!(jm[n], s * j[n]);
        }
    }

    #[test]
    fn truncation_order_is_enough() {
        for z in [0.0, 0.3, 3.0, 10.0, 40.0, 100.0] {
            let n = order_for_full_precision(z);
            let mut j = vec![0.0; n + 2];
            bessel_j_orders(z, &mut j);
            println!("z = {z}: order {n}, J_n = {:.1e}", j[n]);
            assert!(j[n].abs() < 1e-17);
        }
    }
}
