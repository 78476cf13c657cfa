"""Free-play limit cycles of a spindle fin against q and against the gap (issue 24).

For one fin file (a spindle with free-play) at M 2.51, alpha 0: the limit-cycle amplitude
of the fin rotation by the describing function, by shooting (with its Floquet stability)
and by marching the modal model (`aerofin simulate`), at fractions of the linear flutter q
of the contact state; then at three gaps g at the middle q (the homogeneity check: A/g the
same for every g). With `--full-order`, the full-order march at the middle q too (slow:
minutes per run). docs/freeplay.md tabulates the output for the two fins of the study.

    cargo build --release -p aerofin-cli
    .venv/bin/python examples/freeplay_study.py --fin examples/fins/atm_spindle_stiff.json
        [--fractions 0.35,0.53,0.89] [--gaps 0.0025,0.005,0.01] [--full-order]

The march's amplitude is the mean over the 0.1 s windows of the last 1.5 s of 4 s (full
order: of 1-2.5 s) of the largest |theta| in each window; its spread (largest - smallest
window maximum, over the mean) tells a periodic cycle (~0) from a chaotic one (a few %).
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(exe, *args):
    p = subprocess.run([exe, *args], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"aerofin {' '.join(args)}: {p.stderr.strip()}")
    return p.stdout


def window_amplitude(path, t0, t1):
    """Mean and spread of the 0.1 s window maxima of |fin_rotation| over [t0, t1)."""
    windows = {}
    with open(path) as f:
        rows = csv.reader(f)
        head = next(rows)
        it = head.index("fin_rotation")
        for row in rows:
            t = float(row[0])
            if t0 <= t < t1:
                k = int((t - t0) / 0.1 + 1e-9)
                windows[k] = max(windows.get(k, 0.0), abs(float(row[it])))
    v = [windows[k] for k in sorted(windows)]
    mean = sum(v) / len(v)
    return mean, (max(v) - min(v)) / mean


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--aerofin", default=os.path.join(ROOT, "target", "release", "aerofin"))
    ap.add_argument("--fin", default=os.path.join(ROOT, "examples", "fins", "atm_spindle.json"))
    ap.add_argument("--mach", type=float, default=2.51)
    ap.add_argument("--fractions", default="0.35,0.53,0.89")
    ap.add_argument("--gaps", default="0.0025,0.005,0.01")
    ap.add_argument("--full-order", action="store_true")
    a = ap.parse_args()
    exe = a.aerofin
    fin = json.load(open(a.fin))
    common = ["--mach", str(a.mach), "--alpha", "0"]
    fractions = [float(x) for x in a.fractions.split(",")]
    middle = fractions[len(fractions) // 2]
    with tempfile.TemporaryDirectory() as tmp:
        def fin_with_gap(g):
            path = os.path.join(tmp, f"fin_{g}.json")
            fin["mount"]["freeplay"] = g
            json.dump(fin, open(path, "w"))
            return path

        def march(path, q, formulation=None):
            out = os.path.join(tmp, "run.csv")
            v = "5" if q <= 0.6 * q_flutter else "1"
            args = ["simulate", "--fin", path, *common, "--q", str(q), "--perturb-velocity", v,
                    "--out", out]
            if formulation:
                args += ["--duration", "2.5", "--formulation", formulation,
                         "--output-interval", "5e-5"]
                run(exe, *args)
                return window_amplitude(out, 1.0, 2.5)
            run(exe, *args, "--duration", "4")
            return window_amplitude(out, 2.5, 4.0)

        def lco(path, q, method):
            r = json.loads(run(exe, "lco", "--fin", path, *common, "--q", str(q), "--method",
                               method, "--json"))
            return r

        def shooting(path, q):
            """The orbit's JSON, or the reason there is none (Newton did not converge: the
            cycle may not be periodic; see the march's spread)."""
            p = subprocess.run([exe, "lco", "--fin", path, *common, "--q", str(q), "--json"],
                               capture_output=True, text=True)
            if p.returncode == 0:
                return json.loads(p.stdout)["orbit"], None
            return None, p.stderr.strip().splitlines()[-1].removeprefix("error: ")

        g0 = fin["mount"]["freeplay"]
        path = fin_with_gap(g0)
        q_flutter = lco(path, 1000.0, "describing-function")["q_flutter"]
        print(f"{os.path.basename(a.fin)}: k_theta {fin['mount']['hinge_stiffness']} N m/rad, "
              f"g {g0} rad, M {a.mach}; linear flutter q of the contact state {q_flutter:.1f} Pa")
        print("| q [kPa] (q/q_F) | describing function [rad] | shooting [rad] (stable, largest "
              "non-trivial abs(mu), s) | modal march [rad] (spread) | full order [rad] (spread) |")
        print("|---|---|---|---|---|")
        for fr in fractions:
            q = round(fr * q_flutter)
            df = lco(path, q, "describing-function")
            df_a = max(df["lco_amplitude_rad"], default=0.0)
            o, why = shooting(path, q)
            if o:
                mu = o["floquet_multipliers"][0]
                sh = (f"{o['amplitude_rad']:.4e} ({'stable' if o['stable'] else 'unstable'}, "
                      f"{(mu[0] ** 2 + mu[1] ** 2) ** 0.5:.3f}, {o['seconds']:.0f} s)")
            else:
                sh = f"no orbit ({why})"
            m, spread = march(path, q)
            full = "—"
            if a.full_order and fr == middle:
                fa, fs = march(path, q, "full-order")
                full = f"{fa:.4e} ({100 * fs:.2f} %)"
            print(f"| {q / 1e3:.1f} ({fr:.2f}) | {df_a:.4e} | {sh} | {m:.4e} "
                  f"({100 * spread:.2f} %) | {full} |")
        q = round(middle * q_flutter)
        print(f"\nagainst the gap at {q / 1e3:.1f} kPa:")
        print("| g [rad] | shooting [rad] | A/g | modal march [rad] (spread) | A/g |")
        print("|---|---|---|---|---|")
        for g in [float(x) for x in a.gaps.split(",")]:
            path = fin_with_gap(g)
            o, why = shooting(path, q)
            sh = f"{o['amplitude_rad']:.4e} | {o['amplitude_rad'] / g:.4f}" if o else \
                f"no orbit ({why}) | —"
            m, spread = march(path, q)
            print(f"| {g} | {sh} | {m:.4e} ({100 * spread:.2f} %) | {m / g:.4f} |")


if __name__ == "__main__":
    main()
