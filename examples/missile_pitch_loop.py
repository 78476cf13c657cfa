"""Aero-servo-elastic pitch loop: airframe + incidence autopilot + actuator + the fin FMU.

    .venv/bin/pip install fmpy matplotlib
    cargo run --release -p fmu-build                # target/fmu/AeroelasticFin.fmu
    cargo build --release -p aerofin-cli            # optional: the steady-load cross-check
    .venv/bin/python examples/missile_pitch_loop.py [--duration 1.0] [--mesh small]
                     [--thickness 0.003] [--fmu target/fmu/AeroelasticFin.fmu]
                     [--plot examples/missile_pitch_loop.png]

One instance of the AeroelasticFin FMU (FMPy low-level API, fmpy.fmi2.FMU2Slave) is stepped
at a fixed communication step (1 ms) inside a pitch-plane loop:

  airframe (short-period approximation, body axes, small angles, constant speed):
      dα/dt   = q_b − Z_α α − Z_δ δ              Z_α = L_α/(mV), Z_δ = L_δ/(mV)   [1/s]
      dq_b/dt = M_α α + M_q q_b + M_δ δ          M_α, M_q, M_δ                    [1/s², 1/s, 1/s²]
  autopilot (incidence autopilot: PI on the incidence error, pitch-rate damping):
      e = α_cmd − α,   δ_cmd = −(K_p e + K_i ∫e dt) + K_q q_b,   |δ_cmd| ≤ δ_max
      (tail control: a positive fin deflection pitches the nose down, M_δ < 0)
  actuator (first order, time constant τ, loaded through a finite stiffness k_act of the
  actuator/linkage; the hinge moment H of the FMU, positive nose up = increasing δ):
      τ dδ/dt = δ_cmd − δ + H/k_act      (static: δ = δ_cmd + H/k_act)
  fin FMU: inputs Mach, q (constant flight condition) and `alpha` = the fin's local
  incidence α_fin = α + δ; outputs hinge_moment, tip_deflection, flutter_margin, ...

Coupling is explicit (Gauss–Seidel per communication step): the FMU is stepped over
[t, t+h] with α_fin(t) held, then the airframe/autopilot/actuator states are advanced over
the same step (forward Euler) with the hinge moment at t+h. The FMU sub-steps internally
with its own Newmark scheme.

The constants are a generic statically stable tail-controlled missile at M = 2.5
(not a particular vehicle): Z_α = 1.5 /s, Z_δ = 0.25 /s, M_α = −40 /s², M_q = −2 /s,
M_δ = −120 /s²; K_p = 2, K_i = 6 /s, K_q = 0.2 s, δ_max = 20°; τ = 20 ms,
k_act = 1000 N·m/rad. Command: an incidence step of 2° at t = 0.05 s (`--alpha-cmd`).

The fin is the default ATM planform with a 3 mm section (`--thickness`, the FMU parameter
section.thickness) instead of the ATM wind-tunnel model's 2 mm, so that the loop stays
inside the linear plate's validity (tip deflection below about 5 × thickness; the FMU logs a
warning once when it is exceeded): here max |w| ≈ 11 mm against 15 mm. The flexible 2 mm
ATM plate with a 5° step (`--thickness 0.002 --alpha-cmd 5`) deflects ~19 mm at the tip
when settled and ~44 mm in the transient, far outside it.

Printed and checked:
  * the settling time (2 % band of the step) of the loaded loop against the autopilot's
    requirement (0.4 s) and against the same loop without hinge load (the design response);
  * the largest tip deflection against the linear plate's validity (5 × thickness);
  * the settled incidence and fin incidence, the hinge moment at the end, and its relative
    difference from `aerofin steady --json` (static aeroelastic equilibrium) at the settled
    fin incidence, if target/release/aerofin exists.
Exit status 1 if a check fails.
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# Airframe (short period), autopilot, actuator: see the module docstring.
Z_ALPHA, Z_DELTA = 1.5, 0.25  # 1/s
M_ALPHA, M_Q, M_DELTA = -40.0, -2.0, -120.0  # 1/s², 1/s, 1/s²
K_P, K_I, K_Q = 2.0, 6.0, 0.2  # 1, 1/s, s
DELTA_MAX = math.radians(20.0)
TAU = 0.02  # s
K_ACT = 1000.0  # N·m/rad
SETTLING_REQUIREMENT = 0.4  # s, 2 % band
BAND = 0.02
HINGE_TOLERANCE = 1e-2  # relative, FMU at the end vs aerofin steady at the same fin incidence

OUTPUTS = ["hinge_moment", "tip_deflection", "flutter_margin", "q_flutter", "CN", "CM", "CH"]


def settling_time(t, y, target, t_step, band=BAND):
    """Time after t_step from which |y − target| stays within band·|target| (inf if never)."""
    err = np.abs(y - target)
    after = t >= t_step
    outside = np.where(after & (err > band * abs(target)))[0]
    if len(outside) == 0:
        return 0.0
    if outside[-1] + 1 >= len(t):
        return math.inf
    return float(t[outside[-1] + 1] - t_step)


class Loop:
    """Airframe + autopilot + actuator states, advanced by one forward-Euler step."""

    def __init__(self):
        self.alpha = self.qb = self.delta = self.integral = 0.0
        self.delta_cmd = 0.0

    def step(self, alpha_cmd, hinge_moment, h):
        e = alpha_cmd - self.alpha
        self.integral += e * h
        dc = -(K_P * e + K_I * self.integral) + K_Q * self.qb
        self.delta_cmd = min(max(dc, -DELTA_MAX), DELTA_MAX)
        d_alpha = self.qb - Z_ALPHA * self.alpha - Z_DELTA * self.delta
        d_qb = M_ALPHA * self.alpha + M_Q * self.qb + M_DELTA * self.delta
        d_delta = (self.delta_cmd - self.delta + hinge_moment / K_ACT) / TAU
        self.alpha += d_alpha * h
        self.qb += d_qb * h
        self.delta += d_delta * h


def command(t, t_step, amplitude):
    return amplitude if t >= t_step else 0.0


def run_design(n, h, t_step, amplitude):
    """The same loop without hinge load (H = 0): the autopilot's design response."""
    loop, alpha = Loop(), np.zeros(n + 1)
    for k in range(n):
        loop.step(command(k * h, t_step, amplitude), 0.0, h)
        alpha[k + 1] = loop.alpha
    return alpha


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=os.path.join(ROOT, "target", "fmu", "AeroelasticFin.fmu"))
    ap.add_argument("--cli", default=os.path.join(ROOT, "target", "release", "aerofin"),
                    help="aerofin binary for the steady cross-check (skipped if missing)")
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time [s] (default 1.0)")
    ap.add_argument("--step", type=float, default=1e-3, help="communication step [s] (default 1e-3)")
    ap.add_argument("--mesh", choices=["default", "small"], default="default",
                    help="small: mesh.chordwise = 10, mesh.spanwise = 22 (fast)")
    ap.add_argument("--mach", type=float, default=2.5)
    ap.add_argument("--q", type=float, default=60e3, help="dynamic pressure [Pa] (default 60e3)")
    ap.add_argument("--alpha-cmd", type=float, default=2.0, help="incidence step [deg] (default 2)")
    ap.add_argument("--step-time", type=float, default=0.05, help="time of the step [s]")
    ap.add_argument("--thickness", type=float, default=3e-3,
                    help="fin section thickness [m] (default 3e-3; the ATM wing: 2e-3)")
    ap.add_argument("--plot", default=os.path.join(HERE, "missile_pitch_loop.png"))
    args = ap.parse_args()

    h = args.step
    n = int(round(args.duration / h))
    amplitude = math.radians(args.alpha_cmd)

    md = read_model_description(args.fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(args.fmu)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fin")
    wall0 = time.time()
    fmu.instantiate()
    mesh = None
    if args.mesh == "small":
        mesh = (10, 22)
        fmu.setInteger([vr["mesh.chordwise"], vr["mesh.spanwise"]], list(mesh))
    fmu.setReal([vr["section.thickness"]], [args.thickness])
    loop = Loop()
    in_vr = [vr["Mach"], vr["q"], vr["alpha"]]
    out_vr = [vr[o] for o in OUTPUTS]
    fmu.setReal(in_vr, [args.mach, args.q, loop.alpha + loop.delta])
    fmu.setupExperiment(startTime=0.0, stopTime=n * h)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()

    t = np.arange(n + 1) * h
    rec = {k: np.zeros(n + 1) for k in ["alpha_cmd", "alpha", "delta", "delta_cmd", "alpha_fin", *OUTPUTS]}

    def record(k, alpha_cmd, y):
        rec["alpha_cmd"][k] = alpha_cmd
        rec["alpha"][k] = loop.alpha
        rec["delta"][k] = loop.delta
        rec["delta_cmd"][k] = loop.delta_cmd
        rec["alpha_fin"][k] = loop.alpha + loop.delta
        for name, value in zip(OUTPUTS, y):
            rec[name][k] = value

    y = fmu.getReal(out_vr)
    record(0, command(0.0, args.step_time, amplitude), y)
    for k in range(n):
        tk = k * h
        fmu.setReal([vr["alpha"]], [loop.alpha + loop.delta])  # the fin's local incidence
        fmu.doStep(currentCommunicationPoint=tk, communicationStepSize=h)
        y = fmu.getReal(out_vr)
        loop.step(command(tk, args.step_time, amplitude), y[0], h)
        record(k + 1, command(tk + h, args.step_time, amplitude), y)
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)
    wall = time.time() - wall0

    failures = []
    design = run_design(n, h, args.step_time, amplitude)
    ts_design = settling_time(t, design, amplitude, args.step_time)
    ts = settling_time(t, rec["alpha"], amplitude, args.step_time)
    a_end, af_end, h_end = rec["alpha"][-1], rec["alpha_fin"][-1], rec["hinge_moment"][-1]
    print(f"AeroelasticFin pitch loop: M = {args.mach}, q = {args.q:.0f} Pa, mesh {args.mesh}, "
          f"{n} steps of {h * 1e3:g} ms, {args.alpha_cmd:g} deg incidence step at t = {args.step_time:g} s "
          f"(wall {wall:.2f} s)")
    print(f"  settled incidence      {math.degrees(a_end):.4f} deg (command {args.alpha_cmd:g} deg), "
          f"fin deflection {math.degrees(rec['delta'][-1]):.4f} deg, fin incidence {math.degrees(af_end):.4f} deg")
    print(f"  hinge moment at end    {h_end:.6f} N·m (CH {rec['CH'][-1]:.6e}), tip deflection "
          f"{rec['tip_deflection'][-1] * 1e3:.4f} mm, flutter margin {rec['flutter_margin'][-1]:.4f}")
    print(f"  settling time (2 %)    {ts:.3f} s with hinge load, {ts_design:.3f} s design (no hinge load), "
          f"requirement {SETTLING_REQUIREMENT} s")
    if not ts <= SETTLING_REQUIREMENT:
        failures.append("settling time")
    print(f"  {'ok  ' if ts <= SETTLING_REQUIREMENT else 'FAIL'} incidence settles within the autopilot's settling time")
    if min(rec["flutter_margin"]) <= 0:
        failures.append("flutter margin")
    w_max, w_valid = float(np.max(np.abs(rec["tip_deflection"]))), 5 * args.thickness
    print(f"  tip deflection         max |w| {w_max * 1e3:.2f} mm, linear-plate validity 5 t = {w_valid * 1e3:g} mm "
          f"({'inside' if w_max <= w_valid else 'OUTSIDE: the FMU logged a warning'})")

    if os.path.exists(args.cli):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [args.cli, "steady", "--mach", repr(args.mach), "--q", repr(args.q),
                   "--alpha", repr(math.degrees(af_end)), "--json"]
            definition = {"section": {"thickness": args.thickness}}
            if mesh:
                definition["mesh"] = {"chordwise": mesh[0], "spanwise": mesh[1]}
            fin = os.path.join(tmp, "fin.json")
            with open(fin, "w") as f:
                json.dump(definition, f)
            cmd += ["--fin", fin]
            steady = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        rel = abs(h_end - steady["hinge_moment"]) / abs(steady["hinge_moment"])
        ok = rel <= HINGE_TOLERANCE
        print(f"  aerofin steady at the settled fin incidence: hinge_moment {steady['hinge_moment']:.6f} N·m, "
              f"relative difference {rel:.3e} (limit {HINGE_TOLERANCE:g})")
        print(f"  {'ok  ' if ok else 'FAIL'} hinge moment consistent with the steady loads")
        if not ok:
            failures.append("hinge moment vs aerofin steady")
    else:
        print(f"  (no {args.cli}: build it with `cargo build --release -p aerofin-cli` for the steady cross-check)")

    fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    ax[0].plot(t, np.degrees(rec["alpha_cmd"]), "k--", label="α command")
    ax[0].plot(t, np.degrees(rec["alpha"]), label="α airframe (FMU-loaded actuator)")
    ax[0].plot(t, np.degrees(design), ":", label="α design (no hinge load)")
    ax[0].plot(t, np.degrees(rec["delta"]), label="δ fin deflection")
    ax[0].plot(t, np.degrees(rec["alpha_fin"]), label="α + δ fin incidence")
    ax[0].set_ylabel("angle [deg]")
    ax[0].legend(fontsize=8, loc="right")
    ax[0].set_title(f"Pitch loop with the AeroelasticFin FMU, M = {args.mach}, q = {args.q / 1e3:g} kPa, "
                    f"t = {args.thickness * 1e3:g} mm\nincidence step {args.alpha_cmd:g}°, settling {ts:.3f} s")
    ax[1].plot(t, rec["hinge_moment"])
    ax[1].set_ylabel("hinge moment [N·m]")
    ax[2].plot(t, rec["tip_deflection"] * 1e3, label="tip deflection")
    for sign in (1, -1):
        ax[2].axhline(sign * 5 * args.thickness * 1e3, color="grey", ls=":",
                      label="linear-plate validity ±5 t" if sign > 0 else None)
    ax[2].legend(fontsize=8, loc="right")
    ax[2].set_ylabel("tip deflection [mm]")
    ax[3].plot(t, rec["flutter_margin"])
    ax[3].set_ylabel("flutter margin [1]")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=100)
    print(f"  plot: {args.plot}")

    if failures:
        print("FAILED:", "; ".join(failures))
        sys.exit(1)


if __name__ == "__main__":
    main()
