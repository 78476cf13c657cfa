//! Integration tests of the `aerofin` binary: every subcommand runs, its JSON has the keys
//! of the project's interface specification (kept outside the repository), CSV files have their columns, PNG plots decode and are not blank,
//! errors name the problem. A 10 × 22 mesh and short durations keep them fast.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_aerofin");

/// A scratch directory per test, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("aerofin-cli-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn path(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }

    /// The small fin (the ATM wing on a 10 × 22 mesh).
    fn fin(&self) -> PathBuf {
        let p = self.path("fin.json");
        std::fs::write(&p, r#"{"mesh": {"chordwise": 10, "spanwise": 22}}"#).unwrap();
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run aerofin")
}

/// Runs and expects success; returns stdout.
fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "aerofin {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs and expects failure; returns stderr.
fn fails(args: &[&str]) -> String {
    let out = run(args);
    assert!(!out.status.success(), "aerofin {args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

fn json(args: &[&str]) -> Value {
    let s = ok(args);
    serde_json::from_str(&s).unwrap_or_else(|e| panic!("aerofin {args:?}: not JSON ({e}): {s}"))
}

fn has_keys(v: &Value, keys: &[&str]) {
    for k in keys {
        assert!(v.get(k).is_some(), "missing key {k} in {v}");
    }
}

/// Decodes a PNG and checks its size and that more than 1 % of the pixels are not the
/// white background.
fn check_png(path: &Path, min_size: (u32, u32)) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert!(
        info.width >= min_size.0 && info.height >= min_size.1,
        "{}: {} x {}",
        path.display(),
        info.width,
        info.height
    );
    let channels = info.color_type.samples();
    assert!(
        channels >= 3,
        "{}: colour type {:?}",
        path.display(),
        info.color_type
    );
    let pixels = &buf[..info.buffer_size()];
    let total = (info.width * info.height) as usize;
    let ink = pixels
        .chunks(channels)
        .filter(|p| p[..3].iter().any(|&c| c < 250))
        .count();
    let fraction = ink as f64 / total as f64;
    assert!(
        fraction > 0.01,
        "{}: only {:.3} % of the pixels are not background",
        path.display(),
        100.0 * fraction
    );
}

#[test]
fn help_has_examples() {
    let top = ok(&["--help"]);
    assert!(top.contains("Examples:"), "{top}");
    for sub in ["modes", "steady", "simulate", "flutter", "envelope"] {
        let h = ok(&[sub, "--help"]);
        assert!(h.contains("Example"), "{sub} --help has no examples:\n{h}");
        assert!(h.contains("--fin") && h.contains("--json"), "{sub}: {h}");
        // The fin format is documented in the repository, not in a file users lack.
        assert!(h.contains("docs/fin-format.md"), "{sub}: {h}");
        assert!(!h.contains("shared/") && !h.contains("spec/"), "{sub}: {h}");
    }
    assert!(top.contains("docs/fin-format.md"), "{top}");
}

/// Issue 11's magnesium plate (examples/fins/magnesium_plate.json, 16 × 40) at M 3,
/// α 0.01°, T 105.8 K, with the loads of the issue (strips, surface-inclination downwash):
/// the eigenvalues of its still-air state matrix used to stop the search ("did not
/// converge in 1200 QR iterations"); now q_F ≈ 83.8 kPa, mode 2 with mode 1, a crossing
/// inside the range. Above it (--q-min 100 kPa) the answer is flutter at or below q_min,
/// in the JSON and in the text.
#[test]
fn flutter_of_the_magnesium_plate_and_at_or_below_the_range() {
    let fin = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/fins/magnesium_plate.json");
    let fin = fin.to_str().unwrap();
    let args = [
        "flutter",
        "--fin",
        fin,
        "--mach",
        "3.0",
        "--alpha",
        "0.01",
        "--temperature",
        "105.8",
        "--aerodynamics",
        "strip",
        "--piston-downwash",
        "inclination",
    ];
    let v = json(&[&args[..], &["--json"]].concat());
    has_keys(&v, &["q_flutter", "flutter_location", "q_lowest"]);
    let q = v["q_flutter"].as_f64().unwrap();
    assert!((83.0e3..84.5e3).contains(&q), "q_flutter = {q}");
    assert_eq!(v["flutter_location"], "crossing");
    let f = v["flutter_frequency_hz"].as_f64().unwrap();
    assert!((170.0..175.0).contains(&f), "{f}");
    let above = [&args[..], &["--q-min", "100000"]].concat();
    let v = json(&[&above[..], &["--json"]].concat());
    assert_eq!(v["flutter_location"], "at_or_below_lowest_q");
    assert_eq!(v["q_flutter"].as_f64(), Some(100e3));
    assert_eq!(v["q_lowest"].as_f64(), Some(100e3));
    let text = ok(&above);
    assert!(text.contains("flutter at or below q = 100000"), "{text}");
}

#[test]
fn modes_json_and_plot() {
    let s = Scratch::new("modes");
    let fin = s.fin();
    let png = s.path("modes.png");
    let v = json(&[
        "modes",
        "--fin",
        fin.to_str().unwrap(),
        "--json",
        "--plot",
        png.to_str().unwrap(),
    ]);
    has_keys(&v, &["frequencies_hz", "mass_kg"]);
    let f = v["frequencies_hz"].as_array().unwrap();
    assert_eq!(f.len(), 6);
    assert!((f[0].as_f64().unwrap() - 26.4).abs() < 0.5, "{v}");
    check_png(&png, (800, 600));
}

#[test]
fn steady_json_keys_and_rigid() {
    let s = Scratch::new("steady");
    let fin = s.fin();
    let cond = [
        "steady",
        "--fin",
        fin.to_str().unwrap(),
        "--mach",
        "2.51",
        "--q",
        "50000",
        "--alpha",
        "0.5",
        "--json",
    ];
    let eq = json(&cond);
    has_keys(
        &eq,
        &[
            "CN",
            "CA",
            "CM",
            "CL",
            "CD",
            "CH",
            "hinge_moment",
            "tip_deflection",
            "x",
            "Q",
        ],
    );
    assert_eq!(eq["x"].as_array().unwrap().len(), 6);
    assert_eq!(eq["Q"].as_array().unwrap().len(), 6);
    assert!(eq["tip_deflection"].as_f64().unwrap() > 0.0);
    let mut rigid_args = cond.to_vec();
    rigid_args.push("--rigid");
    let rigid = json(&rigid_args);
    assert!(rigid["x"]
        .as_array()
        .unwrap()
        .iter()
        .all(|x| x.as_f64() == Some(0.0)));
    assert_eq!(rigid["tip_deflection"].as_f64(), Some(0.0));
    // Bending of the swept fin washes out the tip: the flexible fin carries less load.
    assert!(eq["CN"].as_f64().unwrap() < rigid["CN"].as_f64().unwrap());
    // Text output.
    let text = ok(&cond[..cond.len() - 1]);
    assert!(
        text.contains("CN") && text.contains("hinge moment"),
        "{text}"
    );
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    // The envelope's text columns read as NaN; every other field must be a number.
    let text_column = |k: usize| matches!(header[k].as_str(), "flutter_location" | "error");
    let rows = lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .map(|(k, f)| {
                    if f.is_empty() || text_column(k) {
                        f64::NAN
                    } else {
                        f.parse().unwrap_or(f64::NAN)
                    }
                })
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn simulate_csv_json_plot_and_equals_steady_at_t0() {
    let s = Scratch::new("simulate");
    let fin = s.fin();
    let csv = s.path("run.csv");
    let png = s.path("run.png");
    let fin = fin.to_str().unwrap();
    let v = json(&[
        "simulate",
        "--fin",
        fin,
        "--mach",
        "2.51",
        "--q",
        "80000",
        "--alpha",
        "0.5",
        "--duration",
        "0.02",
        "--dt",
        "1e-4",
        "--output-interval",
        "5e-4",
        "--perturb-velocity",
        "0.5",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--json",
    ]);
    has_keys(
        &v,
        &[
            "rows",
            "dt",
            "time",
            "CN",
            "CM",
            "CH",
            "hinge_moment",
            "tip_deflection",
            "x",
        ],
    );
    assert_eq!(v["dt"].as_f64(), Some(1e-4));
    let (header, rows) = read_csv(&csv);
    let mut expected = vec!["time".to_string()];
    expected.extend((1..=6).map(|k| format!("x{k}")));
    expected.extend(
        [
            "tip_deflection",
            "tip_le_deflection",
            "tip_te_deflection",
            "tip_twist",
            "CN",
            "CA",
            "CM",
            "CL",
            "CD",
            "CH",
            "hinge_moment",
        ]
        .map(String::from),
    );
    assert_eq!(header, expected);
    assert_eq!(rows.len(), 41);
    assert_eq!(v["rows"].as_u64(), Some(41));
    assert!(rows.iter().flatten().all(|x| x.is_finite()));
    assert!((rows[40][0] - 0.02).abs() < 1e-15);
    // The JSON's final values are the last row, bitwise (shortest round-trip numbers).
    assert_eq!(v["CN"].as_f64(), Some(rows[40][11]));
    assert_eq!(v["hinge_moment"].as_f64(), Some(rows[40][17]));
    // The disturbance makes the history move.
    let w: Vec<f64> = rows.iter().map(|r| r[7]).collect();
    assert!(w.iter().any(|x| (x - w[0]).abs() > 1e-4), "{w:?}");
    check_png(&png, (1000, 1000));

    // t = 0 is the static equilibrium of `aerofin steady`, bitwise (the loads at t = 0 of
    // the disturbed run include the initial velocity; compare them on an undisturbed run).
    let st = json(&[
        "steady", "--fin", fin, "--mach", "2.51", "--q", "80000", "--alpha", "0.5", "--json",
    ]);
    assert_eq!(rows[0][7], st["tip_deflection"].as_f64().unwrap());
    for m in 0..6 {
        assert_eq!(rows[0][1 + m], st["x"][m].as_f64().unwrap(), "x{}", m + 1);
    }
    let quiet = s.path("quiet.csv");
    ok(&[
        "simulate",
        "--fin",
        fin,
        "--mach",
        "2.51",
        "--q",
        "80000",
        "--alpha",
        "0.5",
        "--duration",
        "1e-3",
        "--out",
        quiet.to_str().unwrap(),
    ]);
    let (_, rows) = read_csv(&quiet);
    for (k, name) in [
        (7, "tip_deflection"),
        (10, "tip_twist"),
        (11, "CN"),
        (12, "CA"),
        (13, "CM"),
        (16, "CH"),
        (17, "hinge_moment"),
    ] {
        assert_eq!(rows[0][k], st[name].as_f64().unwrap(), "{name}");
    }
}

#[test]
fn simulate_formulations_agree_for_a_small_disturbance() {
    let s = Scratch::new("formulations");
    let fin = s.fin();
    let fin = fin.to_str().unwrap();
    let mut last = Vec::new();
    for f in ["modal", "linearised", "full-order"] {
        let csv = s.path(&format!("{f}.csv"));
        ok(&[
            "simulate",
            "--fin",
            fin,
            "--mach",
            "2.51",
            "--q",
            "50000",
            "--alpha",
            "0.5",
            "--duration",
            "0.005",
            "--dt",
            "1e-4",
            "--formulation",
            f,
            "--perturb-velocity",
            "0.01",
            "--out",
            csv.to_str().unwrap(),
        ]);
        let (_, rows) = read_csv(&csv);
        assert_eq!(rows.len(), 51, "{f}");
        last.push(rows[50][7]);
    }
    // Tip deflection at the end: the three formulations within 1 % of each other.
    for w in &last[1..] {
        assert!((w - last[0]).abs() < 1e-2 * last[0].abs(), "{last:?}");
    }
}

/// `aerofin simulate` of a spindle fin (10 × 22, k_θ = 800 N·m/rad, g = 2 mrad) writes
/// `fin_rotation` and `actuator_moment` after the clamped columns. In the modal formulation
/// θ is Σ p_k x_k with the pitch participations p of `aerofin modes --json`, and in both
/// formulations the actuator moment is −k_θ D(θ) of the dead zone D (no damping, δ = 0).
/// The disturbance takes the fin through the gap into contact and back.
#[test]
fn simulate_spindle_writes_fin_rotation_and_actuator_moment() {
    let s = Scratch::new("simulate-spindle");
    let fin = s.path("spindle.json");
    std::fs::write(
        &fin,
        r#"{"mesh": {"chordwise": 10, "spanwise": 22}, "hinge": {"x_root": 0.05},
            "mount": {"kind": "spindle", "hinge_stiffness": 800.0, "freeplay": 0.002}}"#,
    )
    .unwrap();
    let fin = fin.to_str().unwrap();
    let modes = json(&["modes", "--fin", fin, "--json"]);
    let p: Vec<f64> = modes["pitch_rad"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let (k_theta, g) = (800.0, 0.002);
    let dead_zone = |e: f64| {
        if e.abs() <= g {
            0.0
        } else {
            e - g * e.signum()
        }
    };
    for f in ["modal", "full-order"] {
        let csv = s.path(&format!("{f}.csv"));
        ok(&[
            "simulate",
            "--fin",
            fin,
            "--mach",
            "2.51",
            "--q",
            "30000",
            "--alpha",
            "0",
            "--duration",
            "0.02",
            "--dt",
            "5e-5",
            "--formulation",
            f,
            "--perturb-velocity",
            "5",
            "--out",
            csv.to_str().unwrap(),
        ]);
        let (header, rows) = read_csv(&csv);
        let n = header.len();
        assert_eq!(header[n - 3], "hinge_moment", "{f}: {header:?}");
        assert_eq!(
            (header[n - 2].as_str(), header[n - 1].as_str()),
            ("fin_rotation", "actuator_moment"),
            "{f}"
        );
        let theta: Vec<f64> = rows.iter().map(|r| r[n - 2]).collect();
        let largest = theta.iter().fold(0.0f64, |a, t| a.max(t.abs()));
        assert!(largest > 1.5 * g, "{f}: max |theta| {largest} rad");
        assert!(theta.iter().any(|t| t.abs() < g), "{f}: never in the gap");
        for r in &rows {
            let (t, m) = (r[n - 2], r[n - 1]);
            let expected = -k_theta * dead_zone(t);
            assert!(
                (m - expected).abs() <= 1e-9 * k_theta * g,
                "{f}: t = {}: M_act {m} vs {expected}",
                r[0]
            );
            if f == "modal" {
                let from_x: f64 = (0..p.len()).map(|k| p[k] * r[1 + k]).sum();
                assert!((t - from_x).abs() <= 1e-12 * largest, "{t} vs {from_x}");
            }
        }
    }
    // A clamped fin keeps its columns.
    let clamped = s.path("clamped.csv");
    ok(&[
        "simulate",
        "--fin",
        s.fin().to_str().unwrap(),
        "--mach",
        "2.51",
        "--q",
        "30000",
        "--alpha",
        "0",
        "--duration",
        "1e-3",
        "--out",
        clamped.to_str().unwrap(),
    ]);
    let (header, _) = read_csv(&clamped);
    assert_eq!(header.last().map(String::as_str), Some("hinge_moment"));
}

#[test]
fn flutter_json_csv_plot() {
    let s = Scratch::new("flutter");
    let fin = s.fin();
    let csv = s.path("sweep.csv");
    let png = s.path("flutter.png");
    let v = json(&[
        "flutter",
        "--fin",
        fin.to_str().unwrap(),
        "--mach",
        "2.51",
        "--alpha",
        "0",
        "--q-max",
        "200000",
        "--steps",
        "21",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    has_keys(
        &v,
        &[
            "q_flutter",
            "flutter_frequency_hz",
            "coupling_modes",
            "zw_zero_q",
            "sweep",
        ],
    );
    let q = v["q_flutter"].as_f64().unwrap();
    assert!((100e3..150e3).contains(&q), "q_flutter = {q}");
    let modes: Vec<u64> = v["coupling_modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_u64().unwrap())
        .collect();
    let mut sorted = modes.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, [1, 2], "1-based coupling modes");
    let sweep = v["sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 21);
    has_keys(
        &sweep[0],
        &[
            "q",
            "frequency_hz",
            "damping_ratio",
            "eigenvalue_re",
            "eigenvalue_im",
        ],
    );
    assert_eq!(sweep[0]["frequency_hz"].as_array().unwrap().len(), 6);
    let (header, rows) = read_csv(&csv);
    assert_eq!(header[0], "q");
    assert!(header.contains(&"damping_ratio_6".to_string()));
    assert_eq!(rows.len(), 21);
    check_png(&png, (1000, 800));
}

#[test]
fn envelope_json_csv_plot_quiet_when_piped() {
    let s = Scratch::new("envelope");
    let fin = s.fin();
    let csv = s.path("envelope.csv");
    let png = s.path("envelope.png");
    let out = run(&[
        "envelope",
        "--fin",
        fin.to_str().unwrap(),
        "--mach",
        "2:3:0.5",
        "--alpha",
        "0,2",
        "--steps",
        "11",
        "--q-max",
        "250000",
        "--jobs",
        "2",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // stderr is a pipe here: no progress bar.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 6);
    for p in points {
        has_keys(
            p,
            &[
                "mach",
                "alpha_deg",
                "q_flutter",
                "flutter_frequency_hz",
                "coupling_modes",
            ],
        );
        assert!(p["q_flutter"].as_f64().is_some(), "{p}");
    }
    // Flutter q grows with Mach at fixed incidence.
    let q = |i: usize| points[i]["q_flutter"].as_f64().unwrap();
    assert_eq!(points[0]["mach"].as_f64(), Some(2.0));
    assert_eq!(points[2]["mach"].as_f64(), Some(2.5));
    assert!(q(0) < q(2) && q(2) < q(4), "{v}");
    let (header, rows) = read_csv(&csv);
    assert_eq!(&header[..3], ["mach", "alpha_deg", "q_flutter"]);
    assert_eq!(rows.len(), 6);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.lines().skip(1).all(|l| l.contains(",crossing,")),
        "{text}"
    );
    // The same point through `aerofin flutter` (same range and steps): same number.
    let single = json(&[
        "flutter",
        "--fin",
        fin.to_str().unwrap(),
        "--mach",
        "2.5",
        "--alpha",
        "2",
        "--steps",
        "11",
        "--q-max",
        "250000",
        "--json",
    ]);
    assert_eq!(single["q_flutter"].as_f64(), Some(q(3)));
    check_png(&png, (1000, 500));
}

/// `aerofin modes` on a spindle (ATM planform, 10 × 22, hinge at 40 % root chord,
/// k_θ = 800 N·m/rad, 2 mrad free-play, I_s = 1e−4 kg·m²): the pitch DOF is the last, each
/// mode has its θ component, the rigid pitch frequency is √(k_θ/(I_h + I_s))/2π, the
/// basis holds the in-gap shape (in-gap frequency 0), and `--basis-error` gives the
/// full-order frequencies: the contact ones below the rigid-pitch frequency equal the
/// basis's, the in-gap ones of modes 2–4 within 0.5 %. The clamped JSON keeps its keys and says `"mount": "clamped"`.
#[test]
fn modes_on_a_spindle_report_the_pitch_dof() {
    let s = Scratch::new("modes-spindle");
    let fin = s.path("spindle.json");
    std::fs::write(
        &fin,
        r#"{"mesh": {"chordwise": 10, "spanwise": 22}, "hinge": {"x_root": 0.04},
            "mount": {"kind": "spindle", "hinge_stiffness": 800.0, "freeplay": 0.002,
                      "spindle_inertia": 1e-4}}"#,
    )
    .unwrap();
    let fin = fin.to_str().unwrap();
    let v = json(&["modes", "--fin", fin, "--json", "--basis-error"]);
    has_keys(
        &v,
        &[
            "frequencies_hz",
            "mass_kg",
            "dof",
            "mount",
            "pitch_dof",
            "pitch_rad",
            "hinge_inertia_kg_m2",
            "spindle_inertia_kg_m2",
            "rigid_pitch_frequency_hz",
            "in_gap_shape",
            "in_gap_frequencies_hz",
            "basis_error",
        ],
    );
    assert_eq!(v["mount"], "spindle");
    assert_eq!(
        v["pitch_dof"].as_u64(),
        Some(v["dof"].as_u64().unwrap() - 1)
    );
    assert_eq!(v["in_gap_shape"], true);
    let floats = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let pitch = floats(&v["pitch_rad"]);
    assert_eq!(pitch.len(), 6);
    assert!(
        pitch.iter().all(|p| p.is_finite() && *p != 0.0),
        "{pitch:?}"
    );
    let i_h = v["hinge_inertia_kg_m2"].as_f64().unwrap();
    let f_pitch = (800.0 / (i_h + 1e-4)).sqrt() / (2.0 * std::f64::consts::PI);
    let reported = v["rigid_pitch_frequency_hz"].as_f64().unwrap();
    eprintln!("I_h = {i_h:.6e} kg m^2, rigid pitch {reported:.3} Hz");
    assert!((reported - f_pitch).abs() < 1e-9 * f_pitch);
    assert!((i_h - 7.685e-4).abs() < 1e-6, "{i_h}");
    let f = floats(&v["frequencies_hz"]);
    let in_gap = floats(&v["in_gap_frequencies_hz"]);
    let contact_full = floats(&v["basis_error"]["contact_full_hz"]);
    let in_gap_full = floats(&v["basis_error"]["in_gap_full_hz"]);
    assert!(
        in_gap[0] < 1e-2 && in_gap_full[0] < 1e-2,
        "{in_gap:?} {in_gap_full:?}"
    );
    // the free-play basis keeps the contact eigenvectors below the rigid-pitch frequency
    // (the rest are the actuator's Ritz vectors: docs/freeplay.md)
    let kept = contact_full.iter().filter(|c| **c < f_pitch).count();
    assert!(kept >= 1, "{contact_full:?}");
    for k in 0..kept {
        assert!((f[k] - contact_full[k]).abs() < 1e-9 * f[k], "contact {k}");
    }
    for k in 1..4 {
        let err = (in_gap[k] - in_gap_full[k]) / in_gap_full[k];
        assert!((0.0..5e-3).contains(&err), "in-gap mode {}: {err}", k + 1);
    }
    let clamped = json(&["modes", "--fin", s.fin().to_str().unwrap(), "--json"]);
    assert_eq!(clamped["mount"], "clamped");
    assert!(clamped.get("pitch_dof").is_none(), "{clamped}");
    assert_eq!(clamped["mass_kg"], v["mass_kg"]);
    let text = ok(&["modes", "--fin", fin]);
    assert!(
        text.contains("mount: spindle") && text.contains("rigid pitch frequency"),
        "{text}"
    );
    let e = fails(&["modes", "--fin", s.fin().to_str().unwrap(), "--basis-error"]);
    assert!(e.contains("--basis-error") && e.contains("clamped"), "{e}");
}

/// `aerofin lco --method`: the methods' names, and a fin without free-play is an error
/// that says what is needed, whichever the method.
#[test]
fn lco_methods_and_errors() {
    let s = Scratch::new("lco-methods");
    let fin = s.fin();
    let fin = fin.to_str().unwrap();
    for method in ["describing-function", "shooting"] {
        let e = fails(&[
            "lco", "--fin", fin, "--mach", "2.51", "--alpha", "0", "--q", "50000", "--method",
            method,
        ]);
        assert!(e.contains("free-play"), "{method}: {e}");
    }
    let e = fails(&[
        "lco", "--fin", fin, "--mach", "2.51", "--alpha", "0", "--method", "harmonic",
    ]);
    assert!(e.contains("--method") && e.contains("harmonic"), "{e}");
}

/// `aerofin lco` cautions above 0.8 of the contact state's flutter q (where the cycle
/// depends on the modal basis: docs/freeplay.md), and only there.
#[test]
fn lco_cautions_near_flutter() {
    let fin = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/fins/atm_spindle.json");
    let fin = fin.to_str().unwrap();
    let run = |q: f64, json_out: bool| {
        let q = format!("{q}");
        let mut a = vec![
            "lco",
            "--fin",
            fin,
            "--mach",
            "2.51",
            "--alpha",
            "0",
            "--method",
            "describing-function",
            "--q",
            &q,
        ];
        if json_out {
            a.push("--json");
        }
        ok(&a)
    };
    let v: Value = serde_json::from_str(&run(50e3, true)).unwrap();
    assert!(v.get("caution").is_none(), "{v}");
    let q_f = v["q_flutter"].as_f64().unwrap();
    let far = run(0.5 * q_f, false);
    assert!(!far.contains("caution"), "{far}");
    let near = run(0.95 * q_f, false);
    assert!(
        near.contains("caution: q = 0.95 q_F") && near.contains("docs/freeplay.md"),
        "{near}"
    );
    let v: Value = serde_json::from_str(&run(0.95 * q_f, true)).unwrap();
    assert!(v["caution"].as_str().unwrap().contains("0.95 q_F"), "{v}");
}

#[test]
fn bad_fin_files_name_the_problem() {
    let s = Scratch::new("badfin");
    let unknown = s.path("unknown.json");
    std::fs::write(&unknown, r#"{"planform": {"spann": 0.2}}"#).unwrap();
    let e = fails(&["modes", "--fin", unknown.to_str().unwrap()]);
    assert!(e.contains("unknown.json") && e.contains("spann"), "{e}");
    assert!(e.contains("docs/fin-format.md"), "{e}");

    let range = s.path("range.json");
    std::fs::write(&range, r#"{"material": {"poisson_ratio": 0.7}}"#).unwrap();
    let e = fails(&[
        "steady",
        "--fin",
        range.to_str().unwrap(),
        "--mach",
        "2",
        "--q",
        "1e4",
        "--alpha",
        "0",
    ]);
    assert!(e.contains("material.poisson_ratio"), "{e}");

    let mount = s.path("mount.json");
    std::fs::write(
        &mount,
        r#"{"mount": {"kind": "spindle", "freeplay": 0.01}}"#,
    )
    .unwrap();
    let e = fails(&["modes", "--fin", mount.to_str().unwrap()]);
    assert!(
        e.contains("mount.hinge_stiffness") && e.contains("required"),
        "{e}"
    );
    std::fs::write(&mount, r#"{"mount": {"hinge_stiffness": 800}}"#).unwrap();
    let e = fails(&["modes", "--fin", mount.to_str().unwrap()]);
    assert!(
        e.contains("mount.hinge_stiffness") && e.contains("clamped"),
        "{e}"
    );

    let syntax = s.path("syntax.json");
    std::fs::write(&syntax, "{\"modes\": 6,\n").unwrap();
    let e = fails(&["modes", "--fin", syntax.to_str().unwrap()]);
    assert!(e.contains("syntax.json") && e.contains("line"), "{e}");

    let missing = s.path("missing.json");
    let e = fails(&["modes", "--fin", missing.to_str().unwrap()]);
    assert!(
        e.contains("missing.json") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn bad_flags_and_values_name_the_problem() {
    let e = fails(&["steady", "--machh", "2", "--q", "1", "--alpha", "0"]);
    assert!(e.contains("--machh"), "{e}");
    let e = fails(&["steady", "--q", "1", "--alpha", "0"]);
    assert!(e.contains("--mach"), "{e}");
    let e = fails(&["steady", "--mach", "0.9", "--q", "1", "--alpha", "0"]);
    assert!(e.contains("--mach 0.9") && e.contains("> 1"), "{e}");
    let e = fails(&["steady", "--mach", "2", "--q", "-5", "--alpha", "0"]);
    assert!(e.contains("--q -5"), "{e}");
    let e = fails(&["envelope", "--mach", "2,x", "--alpha", "0"]);
    assert!(e.contains("--mach") && e.contains("'x'"), "{e}");
    let e = fails(&[
        "simulate",
        "--mach",
        "2",
        "--q",
        "1e4",
        "--alpha",
        "0",
        "--duration",
        "0.01",
        "--formulation",
        "spectral",
        "--out",
        "/dev/null",
    ]);
    assert!(e.contains("spectral") && e.contains("--formulation"), "{e}");
    let e = fails(&[
        "simulate",
        "--mach",
        "2",
        "--q",
        "1e4",
        "--alpha",
        "0",
        "--duration",
        "-1",
        "--out",
        "/dev/null",
    ]);
    assert!(e.contains("--duration"), "{e}");
    let e = fails(&[
        "simulate",
        "--mach",
        "2",
        "--q",
        "1e4",
        "--alpha",
        "0",
        "--duration",
        "0.01",
        "--perturb-mode",
        "9",
        "--out",
        "/dev/null",
    ]);
    assert!(e.contains("--perturb-mode 9"), "{e}");
    let e = fails(&[
        "flutter", "--mach", "2", "--alpha", "0", "--q-min", "5e5", "--q-max", "1e5",
    ]);
    assert!(e.contains("--q-max"), "{e}");
    let e = fails(&[
        "simulate",
        "--mach",
        "2",
        "--q",
        "1e4",
        "--alpha",
        "0",
        "--duration",
        "0.001",
        "--out",
        "/nonexistent-dir/run.csv",
    ]);
    assert!(
        e.contains("--out") && e.contains("/nonexistent-dir/run.csv"),
        "{e}"
    );
}

#[test]
fn closed_stdout_is_not_an_error() {
    // `aerofin flutter ... | head -1`: the pipe closes early; no panic, no error message.
    let s = Scratch::new("pipe");
    let fin = s.fin();
    let mut child = Command::new(BIN)
        .args([
            "flutter", "--mach", "2.5", "--alpha", "0", "--steps", "11", "--fin",
        ])
        .arg(&fin)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked") && !err.contains("error"), "{err}");
}

/// `aerofin linearize`: the JSON keys of the interface specification, consistent shapes,
/// the trim echoed, the .npz archive with its arrays, the outputs at the equilibrium equal
/// to `aerofin steady`'s, and a typed error for a subsonic Mach number.
#[test]
fn linearize_json_npz_and_errors() {
    let s = Scratch::new("linearize");
    let fin = s.fin();
    let fin = fin.to_str().unwrap();
    let npz = s.path("lin.npz");
    let v = json(&[
        "linearize",
        "--fin",
        fin,
        "--mach",
        "2.51",
        "--q",
        "50000",
        "--alpha",
        "1",
        "--json",
        "--out",
        npz.to_str().unwrap(),
    ]);
    has_keys(
        &v,
        &[
            "states",
            "inputs",
            "outputs",
            "A",
            "B",
            "C",
            "D",
            "mach",
            "q",
            "alpha_deg",
            "delta_deg",
        ],
    );
    let len = |k: &str| v[k].as_array().unwrap().len();
    let (ns, ni, no) = (len("states"), len("inputs"), len("outputs"));
    assert_eq!(ni, 2);
    assert!(no >= 7);
    assert_eq!(len("A"), ns);
    assert_eq!(v["A"][0].as_array().unwrap().len(), ns);
    assert_eq!((len("B"), v["B"][0].as_array().unwrap().len()), (ns, ni));
    assert_eq!((len("C"), v["C"][0].as_array().unwrap().len()), (no, ns));
    assert_eq!((len("D"), v["D"][0].as_array().unwrap().len()), (no, ni));
    for k in ["states", "inputs", "outputs"] {
        for s in v[k].as_array().unwrap() {
            assert!(s["name"].is_string() && s["unit"].is_string(), "{k}: {s}");
        }
    }
    let names: Vec<&str> = v["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["name"].as_str().unwrap())
        .collect();
    for name in [
        "tip_deflection",
        "tip_twist",
        "hinge_moment",
        "CN",
        "CM",
        "fin_rotation",
        "actuator_moment",
    ] {
        assert!(names.contains(&name), "{name} missing from {names:?}");
    }
    assert_eq!(v["alpha_deg"].as_f64(), Some(1.0));
    assert_eq!(v["delta_deg"].as_f64(), Some(0.0));
    // the equilibrium's outputs are those of `aerofin steady`
    let steady = json(&[
        "steady", "--fin", fin, "--mach", "2.51", "--q", "50000", "--alpha", "1", "--json",
    ]);
    let y = v["y_equilibrium"].as_array().unwrap();
    for (k, name) in [(0usize, "tip_deflection"), (4, "hinge_moment"), (5, "CN")] {
        let (a, b) = (y[k].as_f64().unwrap(), steady[name].as_f64().unwrap());
        assert!(
            (a - b).abs() <= 1e-9 * b.abs(),
            "{name}: linearize {a} vs steady {b}"
        );
    }
    let bytes = std::fs::read(&npz).unwrap();
    assert_eq!(&bytes[..2], b"PK");
    let text = String::from_utf8_lossy(&bytes);
    for entry in [
        "A.npy",
        "B.npy",
        "C.npy",
        "D.npy",
        "outputs.npy",
        "output_units.npy",
    ] {
        assert!(text.contains(entry), "{entry} missing from the archive");
    }
    let e = fails(&["linearize", "--mach", "0.8", "--q", "50000", "--alpha", "1"]);
    assert!(e.contains("--mach 0.8"), "{e}");
}
