"""Flutter q of an all-movable fin against its actuator stiffness (issue 13).

The ATM planform on a spindle at 40 % root chord (x_h = 0.04 m), one `aerofin flutter` run
per actuator stiffness k_theta, from the value that puts the rigid pitch frequency
f_pitch = sqrt(k_theta / I_h) / 2 pi at half the clamped first bending frequency up to ten
times the clamped first torsion frequency, then the clamped fin (the k_theta -> infinity
limit). I_h and the clamped frequencies come from `aerofin modes --json`. One vector more
than the clamped fin's six is retained on the spindle (docs/mount.md: the last vector
carries the rigid pitch).

    cargo build --release -p aerofin-cli
    .venv/bin/python examples/spindle_stiffness_sweep.py [--mesh small] [--points 9]
        [--aerodynamics lifting-surface|strip] [--csv sweep.csv] [--plot sweep.png]

Prints the table (k_theta, f_pitch, q_F, f_F, coupling modes) and plots q_F against
f_pitch with the clamped value as a line.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def aerofin(exe, *args):
    p = subprocess.run([exe, *args], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"aerofin {' '.join(args)}: {p.stderr.strip()}")
    return json.loads(p.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--aerofin", default=os.path.join(ROOT, "target", "release", "aerofin"))
    ap.add_argument("--mesh", choices=["default", "small"], default="default",
                    help="small: 10 x 22 (seconds)")
    ap.add_argument("--points", type=int, default=9, help="stiffness values (log-spaced)")
    ap.add_argument("--aerodynamics", default="lifting-surface", choices=["lifting-surface", "strip"])
    ap.add_argument("--mach", type=float, default=2.51)
    ap.add_argument("--alpha", type=float, default=0.5, help="deg")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--plot", default=os.path.join(ROOT, "examples", "spindle_stiffness_sweep.png"))
    a = ap.parse_args()

    with open(os.path.join(ROOT, "examples", "fins", "atm.json")) as f:
        fin = json.load(f)
    fin["hinge"] = {"x_root": 0.4 * fin["planform"]["root_chord"]}
    if a.mesh == "small":
        fin["mesh"] = {"chordwise": 10, "spanwise": 22}
    tmp = tempfile.mkdtemp()

    def write(definition):
        path = os.path.join(tmp, "fin.json")
        with open(path, "w") as f:
            json.dump(definition, f)
        return path

    clamped_modes = aerofin(a.aerofin, "modes", "--fin", write(fin), "--json")
    f_bend, f_torsion = clamped_modes["frequencies_hz"][0], clamped_modes["frequencies_hz"][1]
    probe = dict(fin, mount={"kind": "spindle", "hinge_stiffness": 1.0})
    inertia = aerofin(a.aerofin, "modes", "--fin", write(probe), "--json")["hinge_inertia_kg_m2"]
    k_of = lambda f: inertia * (2.0 * math.pi * f) ** 2
    k_lo, k_hi = k_of(0.5 * f_bend), k_of(10.0 * f_torsion)
    flags = ["--mach", str(a.mach), "--alpha", str(a.alpha), "--aerodynamics", a.aerodynamics, "--json"]

    rows = []
    for i in range(a.points):
        k = k_lo * (k_hi / k_lo) ** (i / (a.points - 1))
        spindle = dict(fin, modes=fin["modes"] + 1, mount={"kind": "spindle", "hinge_stiffness": k})
        r = aerofin(a.aerofin, "flutter", "--fin", write(spindle), *flags)
        rows.append((k, math.sqrt(k / inertia) / (2.0 * math.pi), r["q_flutter"], r["flutter_frequency_hz"],
                     r["coupling_modes"]))
    clamped = aerofin(a.aerofin, "flutter", "--fin", write(fin), *flags)

    print(f"ATM planform on a spindle at x_h = {fin['hinge']['x_root']:g} m, M {a.mach}, alpha {a.alpha} deg, "
          f"{a.aerodynamics}; I_h = {inertia:.5e} kg m^2; clamped f1 = {f_bend:.2f} Hz, f2 = {f_torsion:.2f} Hz")
    print(f"{'k_theta [N m/rad]':>18} {'f_pitch [Hz]':>12} {'q_F [kPa]':>10} {'f_F [Hz]':>9} modes")
    for k, fp, q, ff, m in rows:
        qs = f"{q / 1e3:10.3f}" if q is not None else f"{'none':>10}"
        fs = f"{ff:9.2f}" if ff is not None else f"{'-':>9}"
        print(f"{k:18.4g} {fp:12.2f} {qs} {fs} {m}")
    qc = clamped["q_flutter"]
    print(f"{'clamped':>18} {'inf':>12} {qc / 1e3:10.3f} {clamped['flutter_frequency_hz']:9.2f} "
          f"{clamped['coupling_modes']}")

    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["k_theta", "f_pitch_hz", "q_flutter_pa", "flutter_frequency_hz"])
            w.writerows([r[:4] for r in rows])
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4.5))
        pts = [(fp, q / 1e3) for _, fp, q, _, _ in rows if q is not None]
        ax.semilogx([p[0] for p in pts], [p[1] for p in pts], "o-", label="spindle")
        if qc is not None:
            ax.axhline(qc / 1e3, color="k", ls="--", label="clamped")
        for f, name in ((f_bend, "f1 (bending)"), (f_torsion, "f2 (torsion)")):
            ax.axvline(f, color="gray", ls=":")
            ax.text(f, ax.get_ylim()[0], name, rotation=90, va="bottom", ha="right", fontsize=8)
        ax.set_xlabel("rigid pitch frequency sqrt(k/I_h)/2pi [Hz]")
        ax.set_ylabel("flutter q [kPa]")
        ax.set_title(f"ATM planform on a spindle, x_h = 0.4 c, M {a.mach}, {a.aerodynamics}")
        ax.legend()
        fig.tight_layout()
        fig.savefig(a.plot, dpi=120)
        print(f"plot: {a.plot}")


if __name__ == "__main__":
    main()
