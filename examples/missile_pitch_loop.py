"""Aero-servo-elastic pitch loop: airframe + incidence autopilot + servo + the fin FMU on its spindle.

    .venv/bin/pip install fmpy matplotlib
    cargo run --release -p fmu-build                # target/fmu/AeroelasticFin.fmu
    cargo build --release -p aerofin-cli            # optional: the steady and LCO cross-checks
    .venv/bin/python examples/missile_pitch_loop.py [--duration 1.0] [--mesh small]
                     [--thickness 0.003] [--freeplay 0.0] [--reduced-loads 0]
                     [--fmu target/fmu/AeroelasticFin.fmu]
                     [--plot examples/missile_pitch_loop.png]

One instance of the AeroelasticFin FMU (FMPy low-level API, fmpy.fmi2.FMU2Slave) is stepped
at a fixed communication step (1 ms) inside a pitch-plane loop. The fin is all-movable: the
FMU's spindle mount (mount.kind = Spindle, hinge axis at 40 % of the root chord) holds it in
pitch through the actuator's stiffness k_act and free-play g, and the fin rotation θ it
computes is the control deflection of the airframe:

  airframe (short-period approximation, body axes, small angles, constant speed):
      dα/dt   = q_b − Z_α α − Z_δ θ              Z_α = L_α/(mV), Z_δ = L_δ/(mV)   [1/s]
      dq_b/dt = M_α α + M_q q_b + M_δ θ          M_α, M_q, M_δ                    [1/s², 1/s, 1/s²]
  autopilot (incidence autopilot: PI on the incidence error, pitch-rate damping):
      e = α_cmd − α,   δ_cmd = −(K_p e + K_i ∫e dt) + K_q q_b,   |δ_cmd| ≤ δ_max
      (tail control: a positive fin rotation pitches the nose down, M_δ < 0)
  servo (first order, time constant τ): τ dδ/dt = δ_cmd − δ, δ the FMU input `delta`,
      the actuator's commanded position;
  fin FMU: inputs Mach, q (constant flight condition), `alpha` = the airframe incidence α
      and `delta`; the spindle and the actuator spring carry δ to the fin, whose rotation
      θ (`fin_rotation`) follows from the actuator moment −k_act D(θ − δ) (`actuator_moment`)
      against the hinge moment of the loads; outputs also tip_deflection, flutter_margin,
      lco_amplitude.

Coupling is explicit (Gauss–Seidel per communication step): the FMU is stepped over
[t, t+h] with α(t) and δ(t) held, then the airframe/autopilot/servo states are advanced over
the same step (forward Euler) with θ at t+h. The FMU sub-steps internally with its own
Newmark scheme.

The constants are a generic statically stable tail-controlled missile at M = 2.5
(not a particular vehicle): Z_α = 1.5 /s, Z_δ = 0.25 /s, M_α = −40 /s², M_q = −2 /s,
M_δ = −120 /s²; K_p = 2, K_i = 6 /s, K_q = 0.2 s, δ_max = 20°; τ = 20 ms,
k_act = 1000 N·m/rad (`--stiffness`). Command: an incidence step of 2° at t = 0.05 s
(`--alpha-cmd`).

The fin is the default ATM planform with a 3 mm section (`--thickness`) instead of the ATM
wind-tunnel model's 2 mm, so that the loop stays inside the linear plate's validity (tip
deflection below about 5 × thickness; the FMU logs a warning once when it is exceeded).

With free-play (`--freeplay 0.005`, rad, half-width) and no command (`--alpha-cmd 0`) the
fin rattles in a limit cycle inside the loop; its amplitude (half the peak-to-peak of
θ − δ over the last 0.3 s) is printed next to the describing-function estimate
`lco_amplitude` of the FMU and `aerofin lco --method describing-function --q` at the same
flight condition.

Printed and checked:
  * the settling time (2 % band of the step) of the loop against the autopilot's
    requirement (0.4 s) and against the design response (a rigid fin, θ = δ);
  * the largest tip deflection against the linear plate's validity (5 × thickness), and a
    positive flutter margin throughout;
  * without free-play: the static balance of the settled fin (actuator moment against
    −hinge moment) and its rotation θ against `aerofin steady --delta --json` at the settled
    α and δ, if target/release/aerofin exists;
  * with free-play: the limit-cycle amplitude beside the describing function (printed; the
    describing function assumes a sinusoidal cycle, see README "Free-play").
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
K_ACT = 1000.0  # N·m/rad, the actuator's stiffness (FMU mount.hinge_stiffness)
HINGE_X = 0.04  # m, hinge axis at 40 % of the root chord
SETTLING_REQUIREMENT = 0.4  # s, 2 % band
BAND = 0.02
BALANCE_TOLERANCE = 2e-2  # relative, |M_act + M_hinge| / |M_hinge| of the settled fin
STEADY_TOLERANCE = 1e-2  # relative, fin rotation at the end vs aerofin steady at the same α, δ
LCO_WINDOW = 0.3  # s, the window of the limit-cycle amplitude

OUTPUTS = ["hinge_moment", "fin_rotation", "actuator_moment", "tip_deflection", "flutter_margin",
           "q_flutter", "lco_amplitude", "CN", "CM", "CH"]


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
    """Airframe + autopilot + servo states, advanced by one forward-Euler step with the fin
    rotation θ (the FMU's, or θ = δ for the rigid design response)."""

    def __init__(self):
        self.alpha = self.qb = self.delta = self.integral = 0.0
        self.delta_cmd = 0.0

    def step(self, alpha_cmd, theta, h):
        e = alpha_cmd - self.alpha
        self.integral += e * h
        dc = -(K_P * e + K_I * self.integral) + K_Q * self.qb
        self.delta_cmd = min(max(dc, -DELTA_MAX), DELTA_MAX)
        d_alpha = self.qb - Z_ALPHA * self.alpha - Z_DELTA * theta
        d_qb = M_ALPHA * self.alpha + M_Q * self.qb + M_DELTA * theta
        d_delta = (self.delta_cmd - self.delta) / TAU
        self.alpha += d_alpha * h
        self.qb += d_qb * h
        self.delta += d_delta * h


def command(t, t_step, amplitude):
    return amplitude if t >= t_step else 0.0


def run_design(n, h, t_step, amplitude):
    """The same loop with a rigid fin on a rigid actuator (θ = δ): the design response."""
    loop, alpha = Loop(), np.zeros(n + 1)
    for k in range(n):
        loop.step(command(k * h, t_step, amplitude), loop.delta, h)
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
    ap.add_argument("--stiffness", type=float, default=K_ACT,
                    help="actuator stiffness k_act [N·m/rad] (default 1000)")
    ap.add_argument("--freeplay", type=float, default=0.0,
                    help="actuator free-play half-width g [rad] (default 0)")
    ap.add_argument("--reduced-loads", type=float, default=0.0,
                    help="solver.reduced_loads_tolerance (default 0: exact loads; the incidence changes "
                         "every step here, so the reduced-order model fitted at the start serves until "
                         "the command and the exact loads after it)")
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
    fmu.setReal([vr["section.thickness"], vr["hinge.x_root"], vr["mount.hinge_stiffness"],
                 vr["mount.freeplay"]], [args.thickness, HINGE_X, args.stiffness, args.freeplay])
    fmu.setInteger([vr["mount.kind"]], [2])  # Spindle
    fmu.setReal([vr["solver.reduced_loads_tolerance"]], [args.reduced_loads])
    loop = Loop()
    in_vr = [vr["Mach"], vr["q"], vr["alpha"], vr["delta"]]
    out_vr = [vr[o] for o in OUTPUTS]
    fmu.setReal(in_vr, [args.mach, args.q, loop.alpha, loop.delta])
    fmu.setupExperiment(startTime=0.0, stopTime=n * h)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()

    t = np.arange(n + 1) * h
    rec = {k: np.zeros(n + 1) for k in ["alpha_cmd", "alpha", "delta", "delta_cmd", *OUTPUTS]}

    def record(k, alpha_cmd, y):
        rec["alpha_cmd"][k] = alpha_cmd
        rec["alpha"][k] = loop.alpha
        rec["delta"][k] = loop.delta
        rec["delta_cmd"][k] = loop.delta_cmd
        for name, value in zip(OUTPUTS, y):
            rec[name][k] = value

    theta = OUTPUTS.index("fin_rotation")
    y = fmu.getReal(out_vr)
    record(0, command(0.0, args.step_time, amplitude), y)
    for k in range(n):
        tk = k * h
        fmu.setReal([vr["alpha"], vr["delta"]], [loop.alpha, loop.delta])
        fmu.doStep(currentCommunicationPoint=tk, communicationStepSize=h)
        y = fmu.getReal(out_vr)
        loop.step(command(tk, args.step_time, amplitude), y[theta], h)
        record(k + 1, command(tk + h, args.step_time, amplitude), y)
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)
    wall = time.time() - wall0

    failures = []

    def check(ok, what):
        print(f"  {'ok  ' if ok else 'FAIL'} {what}")
        if not ok:
            failures.append(what)

    design = run_design(n, h, args.step_time, amplitude)
    ts_design = settling_time(t, design, amplitude, args.step_time)
    a_end, d_end, th_end = rec["alpha"][-1], rec["delta"][-1], rec["fin_rotation"][-1]
    m_act, m_h = rec["actuator_moment"][-1], rec["hinge_moment"][-1]
    print(f"AeroelasticFin pitch loop: M = {args.mach}, q = {args.q:.0f} Pa, mesh {args.mesh}, "
          f"k_act = {args.stiffness:g} N·m/rad, free-play {args.freeplay:g} rad, {n} steps of "
          f"{h * 1e3:g} ms, {args.alpha_cmd:g} deg incidence step at t = {args.step_time:g} s "
          f"(wall {wall:.2f} s)")
    print(f"  at the end             incidence {math.degrees(a_end):.4f} deg (command {args.alpha_cmd:g} deg), "
          f"actuator δ {math.degrees(d_end):.4f} deg, fin rotation θ {math.degrees(th_end):.4f} deg")
    print(f"                         actuator moment {m_act:.5f} N·m, hinge moment {m_h:.5f} N·m, "
          f"tip deflection {rec['tip_deflection'][-1] * 1e3:.4f} mm, flutter margin "
          f"{rec['flutter_margin'][-1]:.4f}")
    w_max, w_valid = float(np.max(np.abs(rec["tip_deflection"]))), 5 * args.thickness
    print(f"  tip deflection         max |w| {w_max * 1e3:.2f} mm, linear-plate validity 5 t = {w_valid * 1e3:g} mm "
          f"({'inside' if w_max <= w_valid else 'OUTSIDE: the FMU logged a warning'})")
    check(min(rec["flutter_margin"]) > 0, "flutter margin positive throughout")

    if amplitude != 0.0:
        ts = settling_time(t, rec["alpha"], amplitude, args.step_time)
        print(f"  settling time (2 %)    {ts:.3f} s with the aeroelastic fin, {ts_design:.3f} s design "
              f"(rigid fin, θ = δ), requirement {SETTLING_REQUIREMENT} s")
        check(ts <= SETTLING_REQUIREMENT, "incidence settles within the autopilot's settling time")
    if args.freeplay == 0.0:
        # a settled fin is in static balance: the actuator holds the hinge moment
        balance = abs(m_act + m_h) / abs(m_h)
        print(f"  static balance         |M_act + M_hinge| / |M_hinge| = {balance:.3e} "
              f"(limit {BALANCE_TOLERANCE:g}: the plate takes no moment about the hinge axis; the "
              f"hinge moment also holds the axial forces' moment through the section thickness)")
        check(balance <= BALANCE_TOLERANCE, "actuator moment balances the hinge moment")
    else:
        window = t >= t[-1] - LCO_WINDOW
        e = rec["fin_rotation"][window] - rec["delta"][window]
        a_tm = 0.5 * (e.max() - e.min())
        a_df = rec["lco_amplitude"][-1]
        print(f"  free-play limit cycle  amplitude of θ − δ over the last {LCO_WINDOW:g} s: {a_tm:.4e} rad "
              f"({a_tm / args.freeplay:.3f} g); describing function (FMU lco_amplitude) {a_df:.4e} rad")

    if os.path.exists(args.cli):
        with tempfile.TemporaryDirectory() as tmp:
            definition = {"section": {"thickness": args.thickness}, "hinge": {"x_root": HINGE_X},
                          "mount": {"kind": "spindle", "hinge_stiffness": args.stiffness,
                                    "freeplay": args.freeplay}}
            if mesh:
                definition["mesh"] = {"chordwise": mesh[0], "spanwise": mesh[1]}
            fin = os.path.join(tmp, "fin.json")
            with open(fin, "w") as f:
                json.dump(definition, f)
            base = ["--mach", repr(args.mach), "--alpha", repr(math.degrees(a_end)), "--fin", fin, "--json"]
            if args.freeplay == 0.0:
                cmd = [args.cli, "steady", "--q", repr(args.q), "--delta", repr(math.degrees(d_end)), *base]
                steady = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
                rel = abs(th_end - steady["fin_rotation"]) / abs(steady["fin_rotation"])
                print(f"  aerofin steady at the settled α and δ: fin rotation "
                      f"{math.degrees(steady['fin_rotation']):.4f} deg, hinge moment "
                      f"{steady['hinge_moment']:.5f} N·m; fin rotation relative difference {rel:.3e} "
                      f"(limit {STEADY_TOLERANCE:g})")
                check(rel <= STEADY_TOLERANCE, "fin rotation consistent with the static equilibrium")
            else:
                # the describing function, the analysis behind the FMU's lco_amplitude
                cmd = [args.cli, "lco", "--q", repr(args.q), "--method", "describing-function", *base]
                lco = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
                print(f"  aerofin lco at q: {lco}")
    else:
        print(f"  (no {args.cli}: build it with `cargo build --release -p aerofin-cli` for the cross-checks)")

    fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    ax[0].plot(t, np.degrees(rec["alpha_cmd"]), "k--", label="α command")
    ax[0].plot(t, np.degrees(rec["alpha"]), label="α airframe (aeroelastic fin)")
    ax[0].plot(t, np.degrees(design), ":", label="α design (rigid fin, θ = δ)")
    ax[0].plot(t, np.degrees(rec["delta"]), label="δ actuator")
    ax[0].plot(t, np.degrees(rec["fin_rotation"]), label="θ fin rotation")
    ax[0].set_ylabel("angle [deg]")
    ax[0].legend(fontsize=8, loc="right")
    ax[0].set_title(f"Pitch loop with the AeroelasticFin FMU, M = {args.mach}, q = {args.q / 1e3:g} kPa, "
                    f"t = {args.thickness * 1e3:g} mm\nk_act = {args.stiffness:g} N·m/rad, free-play "
                    f"{args.freeplay:g} rad, incidence step {args.alpha_cmd:g}°")
    ax[1].plot(t, rec["hinge_moment"], label="hinge moment (aerodynamic)")
    ax[1].plot(t, rec["actuator_moment"], label="actuator moment")
    ax[1].legend(fontsize=8, loc="right")
    ax[1].set_ylabel("moment [N·m]")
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
