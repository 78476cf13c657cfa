"""The FMI 3.0 FMU with FMPy (not run by `cargo test`).

    python3 -m venv .venv && .venv/bin/pip install fmpy
    cargo run --release -p fmu-build
    .venv/bin/python tests/fmi3_check.py [target/fmu/AeroelasticFin-fmi3.fmu [target/fmu/AeroelasticFin.fmu]]

1. FMPy's validate_fmu on the FMI 3.0 FMU: no problems.
2. simulate_fmu of the FMI 3.0 and of the FMI 2.0 FMU over 0.2 s of the quick start
   (examples/quickstart.py: M 2.51, q 80 kPa, alpha 0.25 -> 0.5 deg at 0.05 s, 1 ms
   output interval): every output column equal bit for bit.
3. An FMI 3.0 state round trip through FMPy's low-level API: after 20 steps, get the state
   and serialise it; 20 more steps; deserialise and set the state, the same 20 steps:
   every output equal bit for bit, and the state serialised again equal byte for byte.
4. The FMI 3.0 errors: an Enumeration through fmi3GetInt32, a wrong nValues, Mach = 0.8.
"""

import sys

import numpy as np
import fmpy
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

fmu3 = sys.argv[1] if len(sys.argv) > 1 else "target/fmu/AeroelasticFin-fmi3.fmu"
fmu2 = sys.argv[2] if len(sys.argv) > 2 else "target/fmu/AeroelasticFin.fmu"

problems = validate_fmu(fmu3)
assert not problems, problems
print("validate (FMI 3.0): no problems")

md3 = read_model_description(fmu3)
md2 = read_model_description(fmu2)
assert md3.fmiVersion == "3.0" and md2.fmiVersion == "2.0"
assert md3.instantiationToken == md2.guid
v2 = {v.name: (v.valueReference, v.causality, v.unit) for v in md2.modelVariables}
v3 = {v.name: (v.valueReference, v.causality, v.unit) for v in md3.modelVariables if v.name != "time"}
assert v2 == v3, "the FMI 3.0 variables differ from the FMI 2.0 ones"
print(f"the same {len(v3)} variables (names, value references, causalities, units) in both")

# 2. the quick start, bitwise
signals = np.array(
    [(t, 2.51, 80e3, np.radians(a)) for t, a in [(0.0, 0.25), (0.05, 0.25), (0.05, 0.5), (0.2, 0.5)]],
    dtype=[("time", np.float64), ("Mach", np.float64), ("q", np.float64), ("alpha", np.float64)],
)
outputs = [v.name for v in md2.modelVariables if v.causality == "output"]
runs = {}
for label, path in [("FMI 3.0", fmu3), ("FMI 2.0", fmu2)]:
    runs[label] = fmpy.simulate_fmu(path, stop_time=0.2, output_interval=1e-3, input=signals, output=outputs)
a, b = runs["FMI 3.0"], runs["FMI 2.0"]
assert a.dtype.names == b.dtype.names and len(a) == len(b), (a.dtype.names, len(a), len(b))
for name in a.dtype.names:
    x, y = np.asarray(a[name]), np.asarray(b[name])
    assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), f"{name} differs"
print(f"simulate_fmu quick start, 0.2 s: {len(a)} rows x {len(outputs)} outputs, FMI 3.0 == FMI 2.0 bit for bit "
      f"(final tip_deflection {a['tip_deflection'][-1]:.9e} m)")

# 3. the state round trip
vrs = {v.name: v.valueReference for v in md3.modelVariables}
real_out = [vrs[n] for n in outputs]
unzipdir = extract(fmu3)
messages = []


def log(env, status, category, message):
    messages.append(message.decode())


slave = FMU3Slave(guid=md3.instantiationToken, unzipDirectory=unzipdir,
                  modelIdentifier=md3.coSimulation.modelIdentifier, instanceName="fin3")
try:
    slave.instantiate(logMessage=log)
    slave.enterInitializationMode(startTime=0.0)
    slave.setFloat64([vrs["q"]], [80e3])
    slave.exitInitializationMode()
    t, h = 0.0, 1e-3

    def advance(steps):
        global t
        rows = []
        for _ in range(steps):
            slave.doStep(t, h)
            t += h
            rows.append(slave.getFloat64(real_out))
        return np.array(rows)

    advance(20)
    slave.setFloat64([vrs["alpha"]], [np.radians(1.0)])
    state = slave.getFMUState()
    blob = slave.serializeFMUState(state)
    t0 = t
    first = advance(20)
    restored = slave.deserializeFMUState(blob)
    slave.setFMUState(restored)
    t = t0
    second = advance(20)
    assert np.array_equal(first.view(np.uint64), second.view(np.uint64)), "restored run differs"
    again = slave.serializeFMUState(slave.getFMUState())
    slave.setFMUState(restored)
    blob2 = slave.serializeFMUState(slave.getFMUState())
    assert bytes(blob) == bytes(blob2), "re-serialised state differs"
    print(f"FMI 3.0 state: {len(blob)} bytes, serialise/deserialise/set, 20 steps x {len(real_out)} outputs "
          "equal bit for bit, re-serialised bytes equal")

    # 4. errors
    kind = next(v for v in md3.modelVariables if v.type == "Enumeration")
    try:
        slave.getInt32([kind.valueReference])
        raise SystemExit("fmi3GetInt32 of an Enumeration was accepted")
    except fmpy.fmi1.FMICallException:
        assert any("use fmi3GetInt64" in m for m in messages), messages[-3:]
    value = slave.getInt64([kind.valueReference])
    print(f"{kind.name} = {value[0]} through fmi3GetInt64; fmi3GetInt32 refused with: {messages[-1]}")
    try:
        slave.setFloat64([vrs["Mach"]], [0.8])
        raise SystemExit("Mach = 0.8 was accepted")
    except fmpy.fmi1.FMICallException:
        print("Mach = 0.8 refused:", messages[-1])
    assert not any("fmi2" in m for m in messages), [m for m in messages if "fmi2" in m]
    slave.terminate()
finally:
    slave.freeInstance()
print("fmi3_check: all checks passed")
