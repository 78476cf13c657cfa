//! Static-correction (load-dependent Ritz) vectors of the spindle's free-play basis
//! (`docs/mount.md`, `docs/freeplay.md`).
//!
//! The actuator acts on the fin only through its pitch DOF: in contact the moment
//! −k_θ (θ − g sign θ) e_θ, in the gap none. The modal basis must represent the fin's
//! response to that point moment in both states. In contact its static response is the
//! rigid pitch r (K_contact r = k_θ e_θ), which the basis holds. Its dynamic response, and
//! the response of the freely pitching in-gap fin to the moment that ends a contact, is
//! the rigid-pitch acceleration with the elastic deformation of its inertia load M r: in
//! the gap (inertia relief) u = K⁺ (e_θ − M r rᵀ e_θ / rᵀ M r), and with
//! K = K_contact − k_θ e_θ e_θᵀ this is u = a r + b K_contact⁻¹ M r. The next vector of
//! the Krylov sequence of the load e_θ is therefore K_contact⁻¹ M r; the sequence
//! v_{j+1} = A⁻¹ M v_j, each vector M-orthogonalised against the basis so far, is Wilson's
//! load-dependent Ritz vectors (Wilson, Yuan & Dickens, "Dynamic analysis by direct
//! superposition of Ritz vectors", Earthquake Eng. Struct. Dyn. 10, 1982; Bathe, *Finite
//! Element Procedures*, 2nd ed., §10.3.3 on static correction). A = K_contact (+ σ M where
//! the contact modes needed a shift: the same sequence with a shifted inverse).

/// The contact eigenvectors the free-play basis of `count` vectors keeps: those with
/// ω < ω_pitch = √(k_θ/(I_h + I_s)), the rigid-pitch frequency, at least one and at most
/// `count` − 2 (so that the rigid pitch and at least one Ritz vector follow). `shapes` are
/// the lowest contact eigenvectors (column-major, `dof` rows, ω ascending); the rest are
/// dropped. Below ω_pitch the contact modes are the plate's modes on a near-rigid
/// actuator; from the pitch mode up, the actuator's point moment is what drives them, and
/// its load-dependent Ritz vectors represent that response where the eigenvectors
/// converge slowly (`docs/freeplay.md`: the modal limit cycle against the number of
/// vectors).
pub fn ritz_split(
    mut shapes: Vec<f64>,
    omega: &[f64],
    dof: usize,
    omega_pitch: f64,
    count: usize,
) -> Vec<f64> {
    let below = omega.iter().filter(|w| **w < omega_pitch).count();
    let keep = below
        .clamp(1, count.saturating_sub(2).max(1))
        .min(omega.len());
    shapes.truncate(keep * dof);
    shapes
}

/// Smallest M-norm of a new vector left after removing its projection on the basis,
/// relative to its own before: below it the basis already holds it to within rounding and
/// the sequence stops.
pub const KRYLOV_INDEPENDENCE: f64 = 1e-10;

/// M-orthonormalises `v` against the columns of `basis` (two Gram–Schmidt passes) and
/// appends it, unless what is left is below [`KRYLOV_INDEPENDENCE`] of its M-norm (the
/// basis already holds it to within rounding) or not finite. Returns whether it was
/// appended.
fn append_orthonormalised(basis: &mut Vec<f64>, mass: &[f64], v: &mut [f64]) -> bool {
    let n = mass.len();
    let m_dot = |a: &[f64], b: &[f64]| -> f64 {
        a.iter().zip(b).zip(mass).map(|((a, b), m)| a * b * m).sum()
    };
    let norm = m_dot(v, v).sqrt();
    for _ in 0..2 {
        for col in basis.chunks_exact(n) {
            let c = m_dot(col, v);
            v.iter_mut().zip(col).for_each(|(v, p)| *v -= c * p);
        }
    }
    let left = m_dot(v, v).sqrt();
    if !(left.is_finite() && left >= KRYLOV_INDEPENDENCE * norm) {
        return false;
    }
    basis.extend(v.iter().map(|v| v / left));
    true
}

/// Appends up to `count` vectors v_{j+1} = A⁻¹ M v_j, v_0 the last column of `basis`
/// (column-major, `mass.len()` rows, M-orthonormal columns), each M-orthonormalised by two
/// Gram–Schmidt passes against every column. `solve` overwrites its argument b with A⁻¹ b.
/// Returns the number appended (fewer than `count` when a vector is dependent to within
/// [`KRYLOV_INDEPENDENCE`]).
pub fn append_krylov_vectors(
    basis: &mut Vec<f64>,
    mass: &[f64],
    mut solve: impl FnMut(&mut [f64]),
    count: usize,
) -> usize {
    let n = mass.len();
    let mut added = 0;
    let mut v = vec![0.0; n];
    while added < count && basis.len() >= n {
        let last = &basis[basis.len() - n..];
        v.iter_mut()
            .zip(last)
            .zip(mass)
            .for_each(|((v, l), m)| *v = l * m);
        solve(&mut v);
        if !append_orthonormalised(basis, mass, &mut v) {
            break;
        }
        added += 1;
    }
    added
}

/// Appends the static-correction (residual-flexibility) vectors of given loads: for each
/// load b (column-major in `loads`, `mass.len()` rows) the static response A⁻¹ b,
/// M-orthonormalised against every column so far. What a truncated basis leaves out of
/// the response to a load is its static part from the modes above it (the
/// mode-acceleration argument: those modes respond quasi-statically to loads well below
/// their frequencies; Bathe, *Finite Element Procedures*, 2nd ed., §9.3.3; MSC NASTRAN's
/// residual vectors, RESVEC); the vector keeps exactly that part. `solve` overwrites its
/// argument b with A⁻¹ b. Returns the number appended: a load whose response the basis
/// already holds (to within [`KRYLOV_INDEPENDENCE`]) adds none.
pub fn append_load_corrections(
    basis: &mut Vec<f64>,
    mass: &[f64],
    mut solve: impl FnMut(&mut [f64]),
    loads: &[f64],
) -> usize {
    let n = mass.len();
    let mut added = 0;
    for b in loads.chunks_exact(n) {
        let mut v = b.to_vec();
        solve(&mut v);
        if append_orthonormalised(basis, mass, &mut v) {
            added += 1;
        }
    }
    added
}
