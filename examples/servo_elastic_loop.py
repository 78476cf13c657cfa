"""Servo-elastic loop of an all-movable fin: a first-order actuator position loop around the
fin's linear model, flexible against rigid, with python-control.

The plant is the linear state-space model of `aerofin linearize` (read from the .npz file it
writes: numpy alone, no project code) about the static equilibrium of the ATM planform on a
spindle (examples/fins/atm_spindle.json, free-play removed: a linear design is made about
a trim in contact; `aerofin lco` treats the free-play). Its input delta [rad] is the
actuator shaft position, its outputs include the fin rotation theta [rad] and the hinge
moment [N m].

The loop (per radian of command delta_c):

    shaft:   delta = K / (tau s + 1) * (delta_c - theta)     (first-order actuator, gain K)
    loop:    L(s) = K / (tau s + 1) * G_theta,delta(s)
    closed:  theta / delta_c = L / (1 + L),  M_h / delta_c = K / (tau s + 1) G_Mh,delta / (1 + L)

The rigid fin is the same fin and mount with one retained vector, the rigid pitch on the
actuator spring (modes = 1; docs/mount.md: the last vector of a spindle's basis carries the
pitch), so the difference between the two is the fin's elastic modes with their
aerodynamics (the lifting-surface correction's lag states included in both).

    cargo build --release -p aerofin-cli
    .venv/bin/pip install control matplotlib
    .venv/bin/python examples/servo_elastic_loop.py [--mach 2.51 --q 50000 --alpha 3]
        [--gain 2 --tau 0.02 --hinge-damping 0.1] [--mesh small] [--plot servo.png]

Prints the open loop's gain and phase margins for the flexible and the rigid fin and the
closed loops' stability, and plots the Bode diagrams (command to fin rotation, command to
hinge moment, and the open loop) with the structural modes marked.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def linear_model(exe, fin, mach, q, alpha, tmp, name):
    """(A, B, C, D, output names, state count) of `aerofin linearize` through its .npz."""
    fin_path = os.path.join(tmp, f"{name}.json")
    with open(fin_path, "w") as f:
        json.dump(fin, f)
    npz = os.path.join(tmp, f"{name}.npz")
    args = [exe, "linearize", "--fin", fin_path, "--mach", str(mach), "--q", str(q), "--alpha", str(alpha),
            "--out", npz]
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"aerofin linearize ({name}): {p.stderr.strip()}")
    m = np.load(npz)
    return {k: m[k] for k in m.files}


def responses(m, omega):
    """Frequency responses of the delta column of (A, B, C, D) at the circular frequencies
    omega [rad/s]: a dict output name -> complex array."""
    a, b, c, d = m["A"], m["B"], m["C"], m["D"]
    col = list(m["inputs"]).index("delta")
    n = a.shape[0]
    eye = np.eye(n)
    out = np.empty((len(omega), c.shape[0]), dtype=complex)
    for k, w in enumerate(omega):
        x = np.linalg.solve(1j * w * eye - a, b[:, col])
        out[k] = c @ x + d[:, col]
    return {str(name): out[:, i] for i, name in enumerate(m["outputs"])}


def loop_margins(control, m, gain, tau, fmax):
    """Gain and phase margins of L = K/(tau s + 1) G_theta,delta (python-control's
    stability_margins on the frequency response, 0.1 Hz to 2.5 fmax: a transfer function of
    this order is too ill-conditioned as polynomials), and the largest real part of the
    closed loop's poles, from its state matrix [[A, B_d], [-K C_theta/tau, -(1 + K D_theta)/tau]]
    (the actuator's shaft position delta the extra state)."""
    f = np.logspace(-1, np.log10(2.5 * fmax), 20000)
    omega = 2 * np.pi * f
    loop = gain / (1j * omega * tau + 1.0) * responses(m, omega)["fin_rotation"]
    gm, pm, _, wpc, wgc, _ = control.stability_margins(control.frd(loop, omega))
    col = list(m["inputs"]).index("delta")
    row = list(m["outputs"]).index("fin_rotation")
    a, b, c, d = m["A"], m["B"][:, col], m["C"][row], m["D"][row, col]
    n = a.shape[0]
    closed = np.zeros((n + 1, n + 1))
    closed[:n, :n] = a
    closed[:n, n] = b
    closed[n, :n] = -gain * c / tau
    closed[n, n] = -(1.0 + gain * d) / tau
    return gm, pm, wpc, wgc, float(np.max(np.linalg.eigvals(closed).real))


def structural_frequencies(m):
    """Damped frequencies [Hz] of the oscillatory eigenvalues of A (damping ratio below 0.5:
    the structural modes, not the aerodynamic lag roots, which can pair up near the real
    axis)."""
    lam = np.linalg.eigvals(m["A"])
    return sorted(l.imag / (2 * np.pi) for l in lam if l.imag > 0 and -l.real / abs(l) < 0.5)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--aerofin", default=os.path.join(ROOT, "target", "release", "aerofin"))
    ap.add_argument("--fin", default=os.path.join(ROOT, "examples", "fins", "atm_spindle.json"))
    ap.add_argument("--mesh", choices=["default", "small"], default="default", help="small: 10 x 22 (seconds)")
    ap.add_argument("--mach", type=float, default=2.51)
    ap.add_argument("--q", type=float, default=50e3, help="dynamic pressure [Pa]")
    ap.add_argument("--alpha", type=float, default=3.0, help="trim incidence [deg]")
    ap.add_argument("--gain", type=float, default=2.0, help="actuator loop gain K [rad/rad]")
    ap.add_argument("--tau", type=float, default=0.02, help="actuator time constant tau [s]")
    ap.add_argument("--hinge-damping", type=float, default=0.1,
                    help="the actuator's damping c_theta [N m s/rad] (mount.hinge_damping)")
    ap.add_argument("--fmax", type=float, default=2000.0, help="highest frequency of the Bode plot [Hz]")
    ap.add_argument("--plot", default=os.path.join(ROOT, "examples", "servo_elastic_loop.png"))
    a = ap.parse_args()
    try:
        import control
    except ImportError:
        sys.exit("python-control is needed: .venv/bin/pip install control")

    with open(a.fin) as f:
        fin = json.load(f)
    if fin.get("mount", {}).get("kind") != "spindle":
        sys.exit(f"{a.fin}: the servo loop needs a spindle-mounted fin (mount.kind = spindle)")
    fin["mount"]["freeplay"] = 0.0
    fin["mount"]["hinge_damping"] = a.hinge_damping
    if a.mesh == "small":
        fin["mesh"] = {"chordwise": 10, "spanwise": 22}
    rigid = json.loads(json.dumps(fin))
    rigid["modes"] = 1
    tmp = tempfile.mkdtemp()
    models = {
        "flexible": linear_model(a.aerofin, fin, a.mach, a.q, a.alpha, tmp, "flexible"),
        "rigid": linear_model(a.aerofin, rigid, a.mach, a.q, a.alpha, tmp, "rigid"),
    }
    print(f"Servo-elastic loop at Mach {a.mach}, q {a.q:.0f} Pa, alpha {a.alpha} deg; "
          f"actuator K = {a.gain}, tau = {a.tau} s")
    f_hz = np.logspace(0, np.log10(a.fmax), 1500)
    omega = 2 * np.pi * f_hz
    curves, modes = {}, {}
    for name, m in models.items():
        g = responses(m, omega)
        act = a.gain / (1j * omega * a.tau + 1.0)
        loop = act * g["fin_rotation"]
        curves[name] = {
            "theta": loop / (1 + loop),
            "hinge": act * g["hinge_moment"] / (1 + loop),
            "loop": loop,
        }
        modes[name] = structural_frequencies(m)
        gm, pm, wpc, wgc, growth = loop_margins(control, m, a.gain, a.tau, a.fmax)
        gm_db = 20 * np.log10(gm) if np.isfinite(gm) and gm > 0 else float("inf")
        stable = "stable" if growth < 0 else "UNSTABLE"
        print(f"  {name:8s} fin ({m['A'].shape[0]:2d} states, modes at "
              f"{', '.join(f'{f:.1f}' for f in modes[name])} Hz):")
        print(f"    gain margin {gm_db:7.2f} dB at {wpc / (2 * np.pi):8.2f} Hz, "
              f"phase margin {pm:7.2f} deg at {wgc / (2 * np.pi):8.2f} Hz; closed loop {stable} "
              f"(largest Re(pole) {growth:.3e} 1/s)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(4, 1, figsize=(9, 12), sharex=True)
    style = {"flexible": dict(color="C0", lw=1.4), "rigid": dict(color="C1", lw=1.2, ls="--")}
    for name, c in curves.items():
        ax[0].semilogx(f_hz, 20 * np.log10(np.abs(c["theta"])), label=f"{name} fin", **style[name])
        ax[1].semilogx(f_hz, np.degrees(np.unwrap(np.angle(c["theta"]))), **style[name])
        ax[2].semilogx(f_hz, 20 * np.log10(np.abs(c["hinge"])), **style[name])
        ax[3].semilogx(f_hz, 20 * np.log10(np.abs(c["loop"])), **style[name])
    for f in modes["flexible"]:
        if f <= a.fmax:
            for axis in ax:
                axis.axvline(f, color="0.7", lw=0.6, zorder=0)
    ax[0].set_ylabel("|theta / delta_c| [dB]")
    ax[1].set_ylabel("phase theta / delta_c [deg]")
    ax[2].set_ylabel("|M_h / delta_c| [dB re 1 N m/rad]")
    ax[3].set_ylabel("|L| open loop [dB]")
    ax[3].axhline(0.0, color="k", lw=0.6)
    ax[3].set_xlabel("frequency [Hz] (grey: the flexible fin's aeroelastic modes)")
    ax[0].legend()
    ax[0].set_title(f"Servo-elastic loop: spindle fin at Mach {a.mach}, q {a.q / 1e3:.0f} kPa, "
                    f"alpha {a.alpha} deg; actuator K {a.gain}, tau {a.tau * 1e3:.0f} ms")
    for axis in ax:
        axis.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.plot, dpi=100)
    print(f"Bode plot: {a.plot}")


if __name__ == "__main__":
    main()
