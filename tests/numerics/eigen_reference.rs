//! The mpmath reference eigenvalues of `eigen_reference.txt` (written by
//! `eigen_reference.py`): the random-fin campaign's state matrices up to 40 × 40, stored
//! with the matrices themselves, so that a change of the model leaves the reference valid.

use nalgebra::{Complex, DMatrix};

/// A stored state matrix and its eigenvalues to 20 digits.
pub struct Reference {
    pub seed: String,
    pub a: DMatrix<f64>,
    pub values: Vec<Complex<f64>>,
}

/// The references, in the file's order.
pub fn references() -> Vec<Reference> {
    let mut lines = include_str!("eigen_reference.txt")
        .lines()
        .filter(|l| !l.starts_with('#'));
    let mut out = Vec::new();
    while let Some(header) = lines.next() {
        let h: Vec<&str> = header.split_whitespace().collect();
        assert_eq!(h.first(), Some(&"matrix"), "header line");
        let n: usize = h[3].parse().expect("size");
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n {
            let row = lines.next().expect("matrix row");
            for (j, v) in row.split_whitespace().enumerate() {
                a[(i, j)] = v.parse().expect("entry");
            }
        }
        let values = (0..n)
            .map(|_| {
                let l = lines.next().expect("eigenvalue");
                let mut p = l.split_whitespace().map(|v| v.parse().expect("part"));
                Complex::new(p.next().expect("re"), p.next().expect("im"))
            })
            .collect();
        out.push(Reference {
            seed: format!("{} {}", h[1], h[2]),
            a,
            values,
        });
    }
    out
}
