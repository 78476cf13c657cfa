"""The Python examples at a small size (pytest).

    .venv/bin/pip install fmpy matplotlib "dask[distributed]" pytest control
    cargo run --release -p fmu-build && cargo build --release -p aerofin-cli
    .venv/bin/python -m pytest -q tests/test_examples.py

Runs examples/missile_pitch_loop.py (10 x 22 mesh, 0.5 s; once with an incidence step, once
with free-play and no command), examples/spindle_stiffness_sweep.py (10 x 22, 4 stiffness
values, strips: the stiff end near the clamped fin) and examples/envelope_sweep.py
(10 x 22 mesh, a 2 x 2 x 1 grid, Dask with 2 workers and sequential) as subprocesses with a
timeout; checks exit status 0, that the CSV and PNG files exist and are non-empty, that each
PNG is larger than 100 x 100 pixels with more than 1 % of its pixels differing from the
background colour, and that the Dask results equal the sequential ones exactly.
Also examples/servo_elastic_loop.py (10 x 22 mesh): both loops' margins printed, both closed
loops stable, the Bode PNG drawn.
Environment: AEROFIN_FMU (default target/fmu/AeroelasticFin.fmu), AEROFIN_BIN (default
target/release/aerofin).
"""

import csv
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FMU = os.environ.get("AEROFIN_FMU", os.path.join(ROOT, "target", "fmu", "AeroelasticFin.fmu"))
PY = sys.executable
TIMEOUT = 150  # s per example, generous on a loaded machine

pytestmark = pytest.mark.skipif(not os.path.exists(FMU), reason=f"no FMU at {FMU} (cargo run --release -p fmu-build)")


def run(args):
    p = subprocess.run([PY, *args], cwd=ROOT, capture_output=True, text=True, timeout=TIMEOUT)
    print(p.stdout)
    print(p.stderr, file=sys.stderr)
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p.stdout


def check_png(path):
    import matplotlib.image as mpimg

    assert os.path.getsize(path) > 0
    img = mpimg.imread(path)
    h, w = img.shape[:2]
    assert h > 100 and w > 100, f"{path}: {w} x {h}"
    px = img.reshape(-1, img.shape[2] if img.ndim == 3 else 1)
    values, counts = np.unique(px, axis=0, return_counts=True)
    background = values[np.argmax(counts)]
    non_bg = float(np.mean(np.any(px != background, axis=1)))
    assert non_bg > 0.01, f"{path}: only {non_bg:.2%} non-background pixels"
    return w, h, non_bg


def read_csv(path):
    assert os.path.getsize(path) > 0
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows
    return rows


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    """A private copy: the examples see one build even if target/fmu is rebuilt meanwhile."""
    path = tmp_path_factory.mktemp("fmu") / "AeroelasticFin.fmu"
    shutil.copyfile(FMU, path)
    return str(path)


def test_missile_pitch_loop(tmp_path, fmu):
    png = tmp_path / "loop.png"
    out = run(["examples/missile_pitch_loop.py", "--fmu", fmu, "--mesh", "small", "--duration", "0.5",
               "--plot", str(png)])
    assert "settling time" in out and "FAIL" not in out
    assert "(inside)" in out, "the default loop should stay inside the linear plate's validity"
    assert "static balance" in out
    check_png(png)


def test_missile_pitch_loop_with_freeplay(tmp_path, fmu):
    png = tmp_path / "lco.png"
    out = run(["examples/missile_pitch_loop.py", "--fmu", fmu, "--mesh", "small", "--duration", "0.5",
               "--alpha-cmd", "0", "--freeplay", "0.005", "--plot", str(png)])
    assert "free-play limit cycle" in out and "FAIL" not in out
    check_png(png)


AEROFIN = os.environ.get("AEROFIN_BIN", os.path.join(ROOT, "target", "release", "aerofin"))


@pytest.mark.skipif(not os.path.exists(AEROFIN), reason="no target/release/aerofin (cargo build --release -p aerofin-cli)")
def test_spindle_stiffness_sweep(tmp_path):
    png, sweep = tmp_path / "sweep.png", tmp_path / "sweep.csv"
    out = run(["examples/spindle_stiffness_sweep.py", "--mesh", "small", "--points", "4", "--aerodynamics", "strip",
               "--csv", str(sweep), "--plot", str(png)])
    rows = read_csv(sweep)
    assert len(rows) == 4
    clamped = float(out.split("clamped")[-1].split()[1]) * 1e3
    # the stiffest actuator (ten times the first torsion frequency) approaches the clamped fin
    assert abs(float(rows[-1]["q_flutter_pa"]) - clamped) < 0.01 * clamped, (rows[-1], clamped)
    check_png(png)


def test_envelope_sweep_dask_equals_sequential(tmp_path, fmu):
    common = ["examples/envelope_sweep.py", "--fmu", fmu, "--small", "--mach", "2,3", "--alpha", "0,2",
              "--q", "50e3", "--workers", "2"]
    seq_csv, dask_csv = tmp_path / "seq.csv", tmp_path / "dask.csv"
    # the Dask run also runs the sequential one in the same process and compares (--compare)
    out = run([*common, "--compare", "--out", str(dask_csv), "--plot", str(tmp_path / "dask.png")])
    assert "identical to sequential" in out and "FAIL" not in out
    run([*common, "--sequential", "--out", str(seq_csv), "--plot", str(tmp_path / "seq.png")])
    seq, dask = read_csv(seq_csv), read_csv(dask_csv)
    assert len(seq) == len(dask) == 4
    assert seq == dask  # the CSV holds repr() of every float: equal text is equal numbers
    for r in dask:
        assert r["status"] == "ok"
        assert math.isfinite(float(r["q_flutter"])) and float(r["q_flutter"]) > 0
    check_png(tmp_path / "dask.png")
    check_png(tmp_path / "seq.png")


def test_four_fins_rig(fmu):
    """The rig script at a small size: 20 ms of boost on two processes of two spindle fins."""
    out = run(["examples/four_fins_rig.py", "--fmu", fmu, "--duration", "0.02"])
    assert "four fins (spindle, boost) on 2 processes" in out
    assert out.count("process with fins") == 2


@pytest.mark.skipif(not os.path.exists(AEROFIN), reason="no target/release/aerofin (cargo build --release -p aerofin-cli)")
def test_servo_elastic_loop(tmp_path):
    pytest.importorskip("control")
    png = tmp_path / "servo.png"
    out = run(["examples/servo_elastic_loop.py", "--aerofin", AEROFIN, "--mesh", "small", "--plot", str(png)])
    margins = [line for line in out.splitlines() if "gain margin" in line]
    assert len(margins) == 2, out  # the flexible and the rigid fin
    for line in margins:
        gm_db = float(line.split("gain margin")[1].split("dB")[0])
        pm = float(line.split("phase margin")[1].split("deg")[0])
        assert gm_db > 0 and pm > 0, line
        assert "closed loop stable" in line, line
    assert "flexible fin" in out and "rigid    fin" in out
    check_png(png)
