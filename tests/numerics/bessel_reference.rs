//! The mpmath reference values J_n(z) of `bessel_reference.txt` (written by
//! `bessel_reference.py`): every order the Mach box's kernel takes at 48 arguments from
//! 0.01 to 100.

/// J_0(z) … J_N(z) at one argument.
pub struct Reference {
    pub z: f64,
    pub values: Vec<f64>,
}

/// The references, in the file's order of arguments.
pub fn references() -> Vec<Reference> {
    let mut out: Vec<Reference> = Vec::new();
    for line in include_str!("bessel_reference.txt").lines() {
        if line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        let (z, n, v): (f64, usize, f64) = (
            f[0].parse().expect("argument"),
            f[1].parse().expect("order"),
            f[2].parse().expect("value"),
        );
        match out.last_mut() {
            Some(r) if r.z == z => r.values.push(v),
            _ => out.push(Reference { z, values: vec![v] }),
        }
        assert_eq!(
            out.last().map(|r| r.values.len()),
            Some(n + 1),
            "orders in sequence"
        );
    }
    out
}
