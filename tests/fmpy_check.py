"""Optional check of the packaged FMU with FMPy (not run by `cargo test`).

    python3 -m venv .venv && .venv/bin/pip install fmpy
    cargo run --release -p fmu-build
    .venv/bin/python tests/fmpy_check.py [target/fmu/AeroelasticFin.fmu]

Validates the FMU, runs a short simulation, and drives the FMU state functions through
FMPy's low-level API. Note: FMPy keeps one global logger proxy, so passing `logger=` to
`simulate_fmu` and simulating again in the same process crashes inside FMPy; this script
uses FMPy's default logger only.
"""

import shutil
import sys

import numpy as np
import fmpy
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

fmu = sys.argv[1] if len(sys.argv) > 1 else "target/fmu/AeroelasticFin.fmu"

problems = validate_fmu(fmu)
assert not problems, problems
print("validate: no problems")

result = fmpy.simulate_fmu(
    fmu,
    stop_time=0.05,
    output_interval=1e-3,
    start_values={"Mach": 2.5, "q": 80e3, "solver.initial_modal_velocity": 0.5},
    output=["tip_deflection", "CN", "hinge_moment", "flutter_margin", "x[1]", "x[2]"],
)
for name in result.dtype.names:
    assert np.all(np.isfinite(result[name])), name
print(f"simulate_fmu: {len(result)} rows, final tip_deflection = {result['tip_deflection'][-1]:.6g} m")

try:
    fmpy.simulate_fmu(fmu, stop_time=0.01, start_values={"Mach": 0.8})
    raise SystemExit("Mach = 0.8 was accepted")
except fmpy.fmi1.FMICallException as e:
    print("Mach = 0.8 refused:", e)

md = read_model_description(fmu)
vrs = {v.name: v.valueReference for v in md.modelVariables}
unzipdir = extract(fmu)
try:
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fin")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    out = [vrs["tip_deflection"], vrs["CN"], vrs["x[1]"]]
    t, h = 0.0, 1e-3
    for _ in range(10):
        slave.doStep(t, h)
        t += h
    state = slave.getFMUstate()
    blob = slave.serializeFMUstate(state)

    def continue_from(t0):
        values, t = [], t0
        for i in range(20):
            slave.setReal([vrs["alpha"]], [np.radians(0.5 + 0.1 * i)])
            slave.doStep(t, h)
            t += h
            values.append(slave.getReal(out))
        return values

    a = continue_from(t)
    slave.setFMUstate(state)
    b = continue_from(t)
    restored = slave.deSerializeFMUstate(blob)
    slave.setFMUstate(restored)
    c = continue_from(t)
    assert a == b == c, "FMU state round trip differs"
    slave.freeFMUstate(state)
    slave.freeFMUstate(restored)
    slave.terminate()
    slave.freeInstance()
    print(f"FMU state get/set and serialise/deserialise ({len(blob)} bytes): identical continuation")
finally:
    shutil.rmtree(unzipdir, ignore_errors=True)

# Issue 11: the magnesium plate of examples/fins/magnesium_plate.json (its first
# fmi2GetReal used to end in fmi2Discard: the eigenvalues of the still-air state matrix did
# not converge), at M 3, alpha 0.01 deg, T 105.8 K, on its 16 x 40 mesh and on 16 x 43; the
# flutter point must agree within the mesh convergence of that fin.
import json
import os

with open(os.path.join(os.path.dirname(__file__), "..", "examples", "fins", "magnesium_plate.json")) as f:
    plate = json.load(f)
# Two sets of loads: the (strips, surface-inclination downwash: q_F 83.8 kPa) and
# the default (the lifting-surface correction, w0 = 0), each on both meshes.
for label, loads in (("strips, inclination", {"solver.aerodynamics": 2, "solver.piston_downwash": 2}),
                     ("default loads", {})):
    flutter = {}
    for spanwise in (40, 43):
        start = {f"{group}.{key}": value for group, keys in plate.items() if isinstance(keys, dict)
                 for key, value in keys.items()}
        start["planform.sweep_le"] = np.radians(plate["planform"]["sweep_le"])
        start.update({"modes": plate["modes"], "mesh.spanwise": spanwise, "Mach": 3.0, "q": 50e3,
                      "alpha": np.radians(0.01), "solver.static_temperature": 105.8})
        start.update(loads)
        r = fmpy.simulate_fmu(fmu, stop_time=0.002, output_interval=1e-3, start_values=start,
                              output=["q_flutter", "flutter_frequency", "flutter_margin", "tip_deflection"])
        q, f = float(r["q_flutter"][-1]), float(r["flutter_frequency"][-1])
        flutter[spanwise] = (q, f)
        print(f"magnesium plate 16 x {spanwise} ({label}): q_flutter = {q:.1f} Pa, flutter frequency = "
              f"{f:.2f} Hz, flutter_margin at 50 kPa = {float(r['flutter_margin'][-1]):.4f}")
        if loads:
            assert 83.0e3 < q < 84.5e3 and 170.0 < f < 175.0, (spanwise, q, f)
    (q40, f40), (q43, f43) = flutter[40], flutter[43]
    assert abs(q40 - q43) < 1e-3 * q43 and abs(f40 - f43) < 1e-3 * f43, flutter
print("fmpy check passed")
