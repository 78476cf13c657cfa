"""Quick start: simulate the AeroelasticFin FMU (default ATM fin) with FMPy.

    python3 -m venv .venv && .venv/bin/pip install fmpy
    cargo run --release -p fmu-build
    .venv/bin/python examples/quickstart.py

An incidence step from 0.25 deg to 0.5 deg at t = 0.05 s, M = 2.51, q = 80 kPa, 0.2 s
(all four inputs given as signals, delta = 0 for the clamped fin, so FMPy has an input for
each).
"""

import sys

import numpy as np
import fmpy

fmu = sys.argv[1] if len(sys.argv) > 1 else "target/fmu/AeroelasticFin.fmu"

signals = np.array(
    [(t, 2.51, 80e3, np.radians(a), 0.0) for t, a in [(0.0, 0.25), (0.05, 0.25), (0.05, 0.5), (0.2, 0.5)]],
    dtype=[("time", np.float64), ("Mach", np.float64), ("q", np.float64), ("alpha", np.float64),
           ("delta", np.float64)],
)
result = fmpy.simulate_fmu(
    fmu,
    stop_time=0.2,
    output_interval=1e-3,
    input=signals,
    output=["tip_deflection", "tip_twist", "hinge_moment", "CN", "CM", "flutter_margin", "q_flutter", "flutter_frequency"],
)
last = result[-1]
first = result[0]
print("AeroelasticFin FMU, default ATM fin, M = 2.51, q = 80 kPa, alpha 0.25 -> 0.5 deg at 0.05 s")
for name in result.dtype.names[1:]:
    print(f"  {name:18s} t=0: {first[name]: .6e}   t={last['time']:.3f}: {last[name]: .6e}")
assert all(np.isfinite(result[n]).all() for n in result.dtype.names)
