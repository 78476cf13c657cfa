//! `aerofin linearize`: the fin's continuous-time linear state-space model (A, B, C, D)
//! about the static equilibrium ([`aerofin::coupling::simulation::state_space`]), as JSON on stdout
//! and as a NumPy `.npz` archive (read by `numpy.load` and by MATLAB through
//! `py.numpy.load`, or any zip + `.npy` reader; no project code needed).

use crate::args::{Common, Condition, ModelSettings};
use crate::output::{print, print_json};
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::simulation::state_space::{
    state_space, Signal, StateSpace, StateSpaceParams, Trim,
};
use aerofin::coupling::stability::eigen::eigen;
use clap::Args;
use nalgebra::DMatrix;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `aerofin linearize`.
#[derive(Args, Debug)]
pub struct LinearizeArgs {
    #[command(flatten)]
    pub common: Common,
    #[command(flatten)]
    pub condition: Condition,
    #[command(flatten)]
    pub model: ModelSettings,
    /// The model as a NumPy .npz archive (arrays A, B, C, D, x_equilibrium,
    /// y_equilibrium, trim = [mach, q, alpha_deg, delta_deg], and the names and units of
    /// the states, inputs and outputs as string arrays).
    #[arg(long, value_name = "FILE.npz")]
    pub out: Option<PathBuf>,
}

#[derive(Serialize)]
struct SignalReport<'a> {
    name: &'a str,
    unit: &'a str,
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct LinearReport<'a> {
    states: Vec<SignalReport<'a>>,
    inputs: Vec<SignalReport<'a>>,
    outputs: Vec<SignalReport<'a>>,
    A: Vec<Vec<f64>>,
    B: Vec<Vec<f64>>,
    C: Vec<Vec<f64>>,
    D: Vec<Vec<f64>>,
    mach: f64,
    q: f64,
    alpha_deg: f64,
    delta_deg: f64,
    /// Modal displacements at the equilibrium.
    x_equilibrium: &'a [f64],
    /// The outputs at the equilibrium (units of `outputs`).
    y_equilibrium: &'a [f64],
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect()
}

fn signals(s: &[Signal]) -> Vec<SignalReport<'_>> {
    s.iter()
        .map(|s| SignalReport {
            name: &s.name,
            unit: &s.unit,
        })
        .collect()
}

/// The model of the arguments.
pub fn model_of(args: &LinearizeArgs) -> Result<StateSpace, String> {
    args.condition.validate()?;
    args.model.validate()?;
    let fin = args.common.load_fin()?;
    let model = AeroelasticModel::new(&fin, args.model.aero()).map_err(|e| e.to_string())?;
    let c = &args.condition;
    let correction =
        ModalCorrection::for_model(&model, c.mach, c.temperature).map_err(|e| e.to_string())?;
    let inputs = c.inputs();
    state_space(
        &model,
        correction.as_ref(),
        Trim {
            mach: inputs.mach,
            q: inputs.q,
            alpha: inputs.alpha,
            delta: inputs.delta,
        },
        StateSpaceParams {
            structural_damping: args.model.structural_damping,
            static_temperature: c.temperature,
            ..StateSpaceParams::default()
        },
    )
    .map_err(|e| e.to_string())
}

pub fn linearize(args: &LinearizeArgs) -> Result<(), String> {
    let ss = model_of(args)?;
    if let Some(path) = &args.out {
        write_npz(path, &ss)
            .map_err(|e| format!("--out {}: cannot write the file: {e}", path.display()))?;
    }
    if args.common.json {
        return print_json(&LinearReport {
            states: signals(&ss.states),
            inputs: signals(&ss.inputs),
            outputs: signals(&ss.outputs),
            A: rows(&ss.a),
            B: rows(&ss.b),
            C: rows(&ss.c),
            D: rows(&ss.d),
            mach: ss.trim.mach,
            q: ss.trim.q,
            alpha_deg: args.condition.alpha,
            delta_deg: args.condition.delta,
            x_equilibrium: &ss.x_equilibrium,
            y_equilibrium: &ss.y_equilibrium,
        });
    }
    let mut s = format!(
        "Linear model at Mach {}, q {} Pa, alpha {} deg, delta {} deg: {} states, {} inputs \
         (alpha, delta [rad]), {} outputs\n",
        ss.trim.mach,
        ss.trim.q,
        args.condition.alpha,
        args.condition.delta,
        ss.states.len(),
        ss.inputs.len(),
        ss.outputs.len()
    );
    if let Ok(e) = eigen(&ss.a) {
        let mut upper: Vec<_> = e.values.into_iter().filter(|l| l.im > 0.0).collect();
        upper.sort_by(|a, b| a.im.total_cmp(&b.im));
        s.push_str("Oscillatory eigenvalues of A (frequency [Hz], damping ratio):\n");
        for l in upper {
            s.push_str(&format!(
                "  {:10.3} Hz  zeta {:+.4e}\n",
                l.im / (2.0 * std::f64::consts::PI),
                -l.re / l.norm()
            ));
        }
    }
    s.push_str("Outputs at the equilibrium:\n");
    for (o, y) in ss.outputs.iter().zip(&ss.y_equilibrium) {
        s.push_str(&format!("  {:18} {:+.6e} {}\n", o.name, y, o.unit));
    }
    print(&s)
}

/// One `.npy` file (format version 1.0, numpy's NEP 1): the magic string, the header
/// dictionary padded with spaces to a multiple of 64 bytes, then the data.
fn npy(descr: &str, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let shape = match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // magic (6) + version (2) + header length (2) + header + '\n' ≡ 0 mod 64
    let pad = (64 - (10 + header.len() + 1) % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

/// A row-major float64 array.
fn npy_f64(shape: &[usize], values: impl Iterator<Item = f64>) -> Vec<u8> {
    let data: Vec<u8> = values.flat_map(f64::to_le_bytes).collect();
    npy("<f8", shape, &data)
}

fn npy_matrix(m: &DMatrix<f64>) -> Vec<u8> {
    let (r, c) = m.shape();
    npy_f64(&[r, c], (0..r).flat_map(|i| (0..c).map(move |j| m[(i, j)])))
}

/// A 1-D array of unicode strings (`<U{width}`, UTF-32 little endian, zero padded).
fn npy_strings<'a>(items: impl Iterator<Item = &'a str> + Clone) -> Vec<u8> {
    let width = items
        .clone()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(0)
        .max(1);
    let mut data = Vec::new();
    let mut count = 0;
    for s in items {
        count += 1;
        let chars: Vec<char> = s.chars().collect();
        for k in 0..width {
            let c = chars.get(k).map_or(0, |&c| c as u32);
            data.extend_from_slice(&c.to_le_bytes());
        }
    }
    npy(&format!("<U{width}"), &[count], &data)
}

/// The model as an uncompressed `.npz` (a zip of `.npy` files, what `numpy.savez` writes).
pub fn write_npz(path: &Path, ss: &StateSpace) -> zip::result::ZipResult<()> {
    use zip::write::SimpleFileOptions;
    let file = std::fs::File::create(path)?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .last_modified_time(zip::DateTime::default());
    let trim = [
        ss.trim.mach,
        ss.trim.q,
        ss.trim.alpha.to_degrees(),
        ss.trim.delta.to_degrees(),
    ];
    let mut files: Vec<(&str, Vec<u8>)> = vec![
        ("A", npy_matrix(&ss.a)),
        ("B", npy_matrix(&ss.b)),
        ("C", npy_matrix(&ss.c)),
        ("D", npy_matrix(&ss.d)),
        (
            "x_equilibrium",
            npy_f64(&[ss.x_equilibrium.len()], ss.x_equilibrium.iter().copied()),
        ),
        (
            "y_equilibrium",
            npy_f64(&[ss.y_equilibrium.len()], ss.y_equilibrium.iter().copied()),
        ),
        ("trim", npy_f64(&[4], trim.into_iter())),
    ];
    for (key, list) in [
        ("states", &ss.states),
        ("inputs", &ss.inputs),
        ("outputs", &ss.outputs),
    ] {
        let names = npy_strings(list.iter().map(|s| s.name.as_str()));
        let units = npy_strings(list.iter().map(|s| s.unit.as_str()));
        files.push((key, names));
        files.push((
            match key {
                "states" => "state_units",
                "inputs" => "input_units",
                _ => "output_units",
            },
            units,
        ));
    }
    for (name, bytes) in files {
        zip.start_file(format!("{name}.npy"), opts)?;
        zip.write_all(&bytes)?;
    }
    zip.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header of every array is padded to a multiple of 64 bytes (NEP 1).
    #[test]
    fn npy_header_alignment() {
        for shape in [vec![3usize], vec![12, 12], vec![1000, 2]] {
            let n: usize = shape.iter().product();
            let bytes = npy_f64(&shape, (0..n).map(|k| k as f64));
            let header = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
            assert_eq!((10 + header) % 64, 0);
            assert_eq!(bytes.len(), 10 + header + 8 * n);
            assert_eq!(bytes[10 + header - 1], b'\n');
        }
        let s = npy_strings(["x1", "xdot12"].into_iter());
        let header = u16::from_le_bytes([s[8], s[9]]) as usize;
        assert_eq!(s.len(), 10 + header + 2 * 6 * 4);
    }
}
