"""The FMU against the command-line tool: the same numbers from both.

    .venv/bin/python tests/fmu_vs_cli.py target/fmu/AeroelasticFin.fmu target/release/aerofin

Builds nothing: run `cargo run --release -p fmu-build` and
`cargo build --release -p aerofin-cli` first, from the same source tree (an FMU older than
the CLI shows up as ~1e-10 differences in (b) when the stepper changed in between). About
10 s on the 2-core machine. Checks, on the default ATM fin with start
values for the parameters (the flight condition, the fin, the solver's Δt):

(a) the FMU's outputs at t = 0 (static equilibrium, solver.start_at_equilibrium = true)
    equal `aerofin steady --json` at the same condition to <= 1e-12 relative (CN, CA, CM,
    CL, CD, CH, hinge_moment, tip deflections, twist, x); the same for the rigid start (strips)
    (solver.start_at_equilibrium = false) against `aerofin steady --rigid`;
(b) FMPy `simulate_fmu` for 0.5 s with an output interval of 5 internal steps equals
    `aerofin simulate` at the same Δt and output interval to <= 1e-9 relative (each column
    scaled by its largest magnitude), disturbed by an initial modal velocity so that the
    history is not constant; shorter runs for the linearised and full-order formulations;
(c) an incidence step given as an FMPy input signal runs, stays finite and moves the loads
    towards `aerofin steady` at the new incidence;
(d) the FMU's q_flutter / flutter_frequency outputs equal `aerofin flutter --json`;
(e) the same with the parameter / fin key `aero_vectors` = 2.

The fin is passed to the CLI as a fin file written from the FMU's parameters, with the
sweep converted from rad exactly as the FMU converts it (x · (180/π), Rust's
f64::to_degrees): no rad value converts to exactly 30.0°, so the FMU's default fin is
30.000000000000004° and `aerofin` without --fin is 30.0°, ~4e-10 apart in the outputs
(reported below, not a failure).
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import fmpy
from fmpy import read_model_description

FMU = sys.argv[1] if len(sys.argv) > 1 else "target/fmu/AeroelasticFin.fmu"
CLI = sys.argv[2] if len(sys.argv) > 2 else "target/release/aerofin"
DURATION = float(os.environ.get("FMU_VS_CLI_DURATION", "0.5"))

MACH, Q, ALPHA_DEG = 2.51, 80e3, 1.0
ALPHA = math.radians(ALPHA_DEG)  # == ALPHA_DEG.to_radians() in Rust (x · (π/180))
DT = 1e-4
INTERVAL = 5 * DT
PERTURB = 0.5  # initial modal velocity of mode 1 [1/s]

failures = []
t_start = time.time()


def check(name, value, limit):
    ok = value <= limit
    print(f"  {'ok  ' if ok else 'FAIL'} {name}: max relative difference {value:.3e} (limit {limit:.0e})")
    if not ok:
        failures.append(name)


def rel(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.maximum(np.abs(b), 1e-300)
    return float(np.max(np.abs(a - b) / scale))


def cli(*args):
    out = subprocess.run([CLI, *args], check=True, capture_output=True, text=True)
    return out.stdout


md = read_model_description(FMU)
start = {v.name: v.start for v in md.modelVariables}
n_modes = int(start["modes"])

# The FMU's default fin as a fin file (degrees as the FMU converts them).
sweep_rad = float(start["planform.sweep_le"])
fin = {
    "planform": {
        "root_chord": float(start["planform.root_chord"]),
        "tip_chord": float(start["planform.tip_chord"]),
        "span": float(start["planform.span"]),
        "sweep_le": sweep_rad * (180.0 / math.pi),
    },
    "section": {k: float(start[f"section.{k}"]) for k in ("thickness", "le_bevel", "te_bevel")},
    "material": {k: float(start[f"material.{k}"]) for k in ("youngs_modulus", "poisson_ratio", "density")},
    "mesh": {"chordwise": int(start["mesh.chordwise"]), "spanwise": int(start["mesh.spanwise"])},
    "modes": n_modes,
    "hinge": {"x_root": float(start["hinge.x_root"])},
}
tmp = tempfile.mkdtemp(prefix="fmu_vs_cli_")
fin_file = os.path.join(tmp, "fin.json")
with open(fin_file, "w") as f:
    json.dump(fin, f)  # json writes repr(float): exact round trip
print(f"fin: the FMU's default (sweep {sweep_rad!r} rad = {fin['planform']['sweep_le']!r} deg), mesh "
      f"{fin['mesh']['chordwise']} x {fin['mesh']['spanwise']}, {n_modes} modes")

# Parameters as start values: the condition, the fin (explicitly), the solver's Δt.
params = {
    "Mach": MACH,
    "q": Q,
    "alpha": ALPHA,
    "planform.sweep_le": sweep_rad,
    "planform.span": fin["planform"]["span"],
    "material.youngs_modulus": fin["material"]["youngs_modulus"],
    "mesh.chordwise": fin["mesh"]["chordwise"],
    "mesh.spanwise": fin["mesh"]["spanwise"],
    "modes": n_modes,
    "solver.dt": DT,
}
xs = [f"x[{k}]" for k in range(1, n_modes + 1)]
LOADS = ["CN", "CA", "CM", "CL", "CD", "CH", "hinge_moment"]
TIP = ["tip_deflection", "tip_le_deflection", "tip_te_deflection", "tip_twist"]
cond = ["--mach", repr(MACH), "--q", repr(Q), "--alpha", repr(ALPHA_DEG), "--fin", fin_file]


def steady_vs_t0(result, steady, label):
    worst = 0.0
    for k in LOADS + TIP:
        worst = max(worst, rel(result[k][0], steady[k]))
    worst = max(worst, rel([result[x][0] for x in xs], steady["x"]))
    check(label, worst, 1e-12)
    return worst


# (a) t = 0 against aerofin steady.
print(f"(a) outputs at t = 0 vs aerofin steady (M = {MACH}, q = {Q} Pa, alpha = {ALPHA_DEG} deg)")
r0 = fmpy.simulate_fmu(FMU, stop_time=INTERVAL, output_interval=INTERVAL, start_values=params,
                       output=LOADS + TIP + xs)
steady = json.loads(cli("steady", *cond, "--json"))
a_eq = steady_vs_t0(r0, steady, "static equilibrium (CN, CA, CM, CL, CD, CH, hinge_moment, tip, x)")
# Strips here: released from rest away from its equilibrium the fin accelerates, and with
# the lifting-surface correction the FMU's loads at t = 0 include the correction's
# added-mass term A2 xddot(0) (5.8e-5 of the hinge moment at this condition), which the
# static loads of `steady --rigid` do not have.
r0r = fmpy.simulate_fmu(FMU, stop_time=INTERVAL, output_interval=INTERVAL,
                        start_values={**params, "solver.start_at_equilibrium": False, "solver.aerodynamics": 2},
                        output=LOADS + TIP + xs)
rigid = json.loads(cli("steady", *cond, "--rigid", "--aerodynamics", "strip", "--json"))
a_rigid = steady_vs_t0(r0r, rigid, "rigid start vs aerofin steady --rigid")
default_steady = json.loads(cli("steady", "--mach", repr(MACH), "--q", repr(Q), "--alpha", repr(ALPHA_DEG), "--json"))
d = max(rel(r0[k][0], default_steady[k]) for k in LOADS)
print(f"  note: against `aerofin steady` without --fin (sweep exactly 30 deg): {d:.3e} relative "
      "(the FMU's rad parameter cannot hold 30 deg exactly)")

# (b) time histories.
print(f"(b) time history, dt = {DT} s, output interval {INTERVAL} s, initial modal velocity {PERTURB} 1/s")
cols = ["time"] + [f"x{k}" for k in range(1, n_modes + 1)] + TIP + LOADS
fmu_names = ["time"] + xs + TIP + LOADS


def history(formulation, fmi_value, duration, dt=DT, reduced=0.0):
    """FMU vs CLI at internal step dt (0: the default T_min/pi^2), output every 5 steps;
    `reduced` > 0: the reduced-order loads with that tolerance (FMU parameter
    solver.reduced_loads_tolerance, CLI --reduced-loads). Returns the worst difference and
    the FMU's result."""
    csv = os.path.join(tmp, f"{formulation}-{reduced}.csv")
    if dt == 0.0:
        # The default step, as the CLI reports it (the same formula runs in the FMU).
        probe = json.loads(cli("simulate", *cond, "--duration", "1e-6", "--out", csv, "--json"))
        interval = 5 * probe["dt"]
    else:
        interval = 5 * dt
    t0 = time.time()
    r = fmpy.simulate_fmu(FMU, stop_time=duration, output_interval=interval,
                          start_values={**params, "solver.dt": dt, "solver.formulation": fmi_value,
                                        "solver.initial_modal_velocity": PERTURB,
                                        "solver.reduced_loads_tolerance": reduced},
                          output=xs + TIP + LOADS)
    t_fmu = time.time() - t0
    t0 = time.time()
    cli("simulate", *cond, "--duration", repr(duration), "--dt", repr(dt), "--output-interval", repr(interval),
        "--formulation", formulation, "--perturb-velocity", repr(PERTURB), "--out", csv,
        *(["--reduced-loads", repr(reduced)] if reduced > 0 else []))
    t_cli = time.time() - t0
    c = np.genfromtxt(csv, delimiter=",", names=True)
    assert list(c.dtype.names) == cols, c.dtype.names
    assert len(c) == len(r), (len(c), len(r))
    worst, worst_col, bitwise = 0.0, "", True
    for fc, cc in zip(fmu_names, cols):
        a, b = np.asarray(r[fc], float), np.asarray(c[cc], float)
        scale = max(np.max(np.abs(b)), 1e-300)
        e = float(np.max(np.abs(a - b)) / scale)
        bitwise &= bool(np.array_equal(a, b))
        if e > worst:
            worst, worst_col = e, cc
    amp = np.max(np.abs(c["tip_deflection"] - c["tip_deflection"][0]))
    label = f"{formulation}{', reduced-order loads ' + repr(reduced) if reduced > 0 else ''}"
    check(f"{label}, dt = {interval / 5:.6g} s, {duration} s, {len(c)} rows (worst column {worst_col or '-'}; bitwise identical: "
          f"{bitwise}; FMPy {t_fmu:.1f} s, CLI {t_cli:.1f} s; tip oscillation {amp * 1e3:.3f} mm)", worst, 1e-9)
    return worst, r


b, runs = {}, {}
for key, args in [("modal", ("modal", 1, DURATION)),
                  ("modal (default dt)", ("modal", 1, 0.05, 0.0)),
                  ("modal, reduced-order loads", ("modal", 1, DURATION, DT, 1e-8)),
                  ("linearised", ("linearised", 3, min(DURATION, 0.1))),
                  ("full-order", ("full-order", 2, 0.01))]:
    b[key], runs[key] = history(*args)
# The reduced-order loads against the exact ones (both FMU runs): each output column's
# largest difference relative to its largest magnitude.
exact_run, reduced_run = runs["modal"], runs["modal, reduced-order loads"]
differences = {k: float(np.max(np.abs(np.asarray(reduced_run[k], float) - np.asarray(exact_run[k], float)))
                       / max(np.max(np.abs(np.asarray(exact_run[k], float))), 1e-300))
               for k in xs + TIP + LOADS}
worst_key = max(differences, key=differences.get)
check(f"modal: reduced-order loads (tolerance 1e-8) vs exact loads, the FMU's outputs (worst column {worst_key}; "
      f"tip_deflection {differences['tip_deflection']:.1e}, CN {differences['CN']:.1e})", differences[worst_key], 1e-6)

# (c) incidence step as an input signal.
print("(c) incidence step 1 -> 2 deg at t = 0.05 s as an FMPy input signal")
a1, a2, t_step, t_end = ALPHA, math.radians(2.0), 0.05, 0.3
signal = np.array([(0.0, MACH, Q, a1), (t_step, MACH, Q, a1), (t_step, MACH, Q, a2), (t_end, MACH, Q, a2)],
                  dtype=[("time", np.float64), ("Mach", np.float64), ("q", np.float64), ("alpha", np.float64)])
t0 = time.time()
rs = fmpy.simulate_fmu(FMU, stop_time=t_end, output_interval=1e-3, input=signal,
                       start_values={**params, "solver.structural_damping": 0.02},
                       output=["alpha"] + LOADS + TIP + xs)
finite = all(np.all(np.isfinite(rs[n])) for n in rs.dtype.names)
print(f"  {'ok  ' if finite else 'FAIL'} {len(rs)} rows in {time.time() - t0:.1f} s, all finite: {finite}")
if not finite:
    failures.append("incidence step finite")
before = rs[rs["time"] < t_step]
after_alpha = rs["alpha"][rs["time"] > t_step + 1e-9]
stepped = np.allclose(before["alpha"], a1) and np.allclose(after_alpha, a2)
print(f"  {'ok  ' if stepped else 'FAIL'} alpha follows the step (t < {t_step}: {math.degrees(before['alpha'][-1]):.3f} "
      f"deg, after: {math.degrees(after_alpha[-1]):.3f} deg)")
if not stepped:
    failures.append("incidence step applied")
steady_vs_t0(rs, steady, "t = 0 of this run vs aerofin steady at 1 deg")
s2 = json.loads(cli("steady", *cond[:4], "--alpha", "2.0", *cond[6:], "--structural-damping", "0.02", "--json"))
tail = rs[rs["time"] > t_end - 0.05]
for k in ("hinge_moment", "tip_deflection"):
    m = float(np.mean(tail[k]))
    e = abs(m - s2[k]) / abs(s2[k])
    ok = e < 0.1
    print(f"  {'ok  ' if ok else 'FAIL'} mean {k} over the last 50 ms {m:.6e} vs aerofin steady at 2 deg "
          f"{s2[k]:.6e} ({e:.2%})")
    if not ok:
        failures.append(f"incidence step settles: {k}")

# (d) the flutter outputs.
print("(d) flutter outputs at t = 0 vs aerofin flutter")
rf = fmpy.simulate_fmu(FMU, stop_time=INTERVAL, output_interval=INTERVAL, start_values=params,
                       output=["q_flutter", "flutter_frequency", "flutter_margin"])
fl = json.loads(cli("flutter", "--mach", repr(MACH), "--alpha", repr(ALPHA_DEG), "--fin", fin_file, "--json"))
d_q = rel(rf["q_flutter"][0], fl["q_flutter"])
d_f = rel(rf["flutter_frequency"][0], fl["flutter_frequency_hz"])
check(f"q_flutter {rf['q_flutter'][0]:.6f} Pa, frequency {rf['flutter_frequency'][0]:.6f} Hz", max(d_q, d_f), 1e-12)
d_m = rel(rf["flutter_margin"][0], 1.0 - Q / fl["q_flutter"])
check("flutter_margin = 1 - q/q_flutter", d_m, 1e-12)

# (e) the same with the aerodynamic static-correction vectors (parameter and fin key
# `aero_vectors`): the FMU builds the same basis as the CLI.
print("(e) flutter outputs with aero_vectors = 2 vs aerofin flutter")
fin_av = os.path.join(tmp, "fin_aero_vectors.json")
with open(fin_av, "w") as f:
    json.dump({**fin, "aero_vectors": 2}, f)
rv = fmpy.simulate_fmu(FMU, stop_time=INTERVAL, output_interval=INTERVAL,
                       start_values={**params, "aero_vectors": 2},
                       output=["q_flutter", "flutter_frequency", "x[8]"])
fv = json.loads(cli("flutter", "--mach", repr(MACH), "--alpha", repr(ALPHA_DEG), "--fin", fin_av, "--json"))
d_v = max(rel(rv["q_flutter"][0], fv["q_flutter"]), rel(rv["flutter_frequency"][0], fv["flutter_frequency_hz"]))
check(f"q_flutter {rv['q_flutter'][0]:.6f} Pa (6 modes: {rf['q_flutter'][0]:.6f} Pa), 8 vectors", d_v, 1e-12)
if not rv["q_flutter"][0] < rf["q_flutter"][0]:
    failures.append("aero_vectors lowers q_flutter")

print(f"summary: (a) {a_eq:.3e} equilibrium, {a_rigid:.3e} rigid; (b) "
      + ", ".join(f"{k} {v:.3e}" for k, v in b.items())
      + f"; (d) {max(d_q, d_f):.3e}; wall {time.time() - t_start:.1f} s")
if failures:
    print("FAILED:", "; ".join(failures))
    sys.exit(1)
print("fmu vs cli: all checks passed")
