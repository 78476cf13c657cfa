"""Four fins in flight through FMPy, as a missile simulation runs them: sizes a rig.

    .venv/bin/pip install fmpy
    cargo run --release -p fmu-build
    .venv/bin/python examples/four_fins_rig.py [--duration 1] [--clamped] [--held] [--processes 2]

Four instances of the FMU (the ATM planform with a 3 mm section, on the spindle mount unless
--clamped), stepped in 1 ms communication steps by FMPy's FMI 2 API, in --processes worker
processes (default 2, the cores of this machine) of two fins each. Fin k (0..3) sees at
time t

    alpha = 1 deg + 1 deg sin(2 pi 3 t + k),  delta = 1 deg sin(2 pi 5 t + k/2),
    Mach  = 2.2 + 0.3 t,  q = 50 kPa + 10 kPa/s t   (--held: Mach 2.2, q 50 kPa),

all four inputs set in one fmi2SetReal per step, and flutter_margin read after every step.
Prints, per process, the set-up time (instantiate and initialise) and the wall time per
simulated second of the stepping, and the slower process's: <= 1 s is real time.
"""

import argparse
import math
import multiprocessing
import shutil
import sys
import tempfile
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

H = 1e-3


def inputs(k, t, held):
    alpha = math.radians(1.0 + math.sin(2 * math.pi * 3 * t + k))
    delta = math.radians(math.sin(2 * math.pi * 5 * t + 0.5 * k))
    if held:
        return [2.2, 50e3, alpha, delta]
    return [2.2 + 0.3 * t, 50e3 + 10e3 * t, alpha, delta]


def fly(args):
    """Runs fins `ks` for `duration` s; returns (set-up s, stepping s, last margins)."""
    fmu, ks, duration, clamped, held = args
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(fmu)
    t0 = time.perf_counter()
    fins = []
    for k in ks:
        f = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=f"fin{k}")
        f.instantiate()
        f.setReal([vr["section.thickness"]], [0.003])
        if not clamped:
            f.setInteger([vr["mount.kind"]], [2])
        f.setReal([vr["Mach"], vr["q"], vr["alpha"], vr["delta"]], inputs(k, 0.0, held))
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()
        fins.append((k, f))
    setup = time.perf_counter() - t0
    u = [vr["Mach"], vr["q"], vr["alpha"], vr["delta"]]
    margin = [vr["flutter_margin"]]
    steps = int(round(duration / H))
    last = {}
    t0 = time.perf_counter()
    for s in range(steps):
        t = s * H
        for k, f in fins:
            f.setReal(u, inputs(k, t, held))
            f.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            last[k] = f.getReal(margin)[0]
    stepping = time.perf_counter() - t0
    for _, f in fins:
        f.terminate()
        f.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)
    return setup, stepping, last


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmu", default="target/fmu/AeroelasticFin.fmu")
    p.add_argument("--duration", type=float, default=1.0, help="simulated time [s]")
    p.add_argument("--clamped", action="store_true", help="clamped fins instead of the spindle")
    p.add_argument("--held", action="store_true", help="Mach and q held")
    p.add_argument("--processes", type=int, default=2, choices=[1, 2, 4])
    a = p.parse_args()
    groups = [list(range(i, 4, a.processes)) for i in range(a.processes)]
    jobs = [(a.fmu, ks, a.duration, a.clamped, a.held) for ks in groups]
    with multiprocessing.Pool(a.processes) as pool:
        results = pool.map(fly, jobs)
    for ks, (setup, stepping, last) in zip(groups, results):
        margins = ", ".join(f"fin {k}: {m:.5f}" for k, m in sorted(last.items()))
        print(f"process with fins {ks}: set-up {setup:.2f} s, stepping {stepping / a.duration:.3f} s per "
              f"simulated s; flutter_margin at the end: {margins}")
    worst = max(r[1] for r in results) / a.duration
    case = ("clamped" if a.clamped else "spindle") + (", Mach and q held" if a.held else ", boost")
    print(f"four fins ({case}) on {a.processes} processes: {worst:.3f} s wall per simulated s "
          f"({'real time' if worst <= 1.0 else f'{worst:.1f}x slower than real time'})")
    for _, _, last in results:
        assert all(math.isfinite(m) for m in last.values())


if __name__ == "__main__":
    sys.exit(main())
