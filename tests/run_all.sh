#!/usr/bin/env bash
# Runs every test of the project (the README's test command): the Rust workspace (unit
# tests, validation against physics.md (the project's physics specification, kept outside
# the repository), C-ABI dlopen tests, CLI tests, the bounded random-fin campaign, model-description
# drift), then the packaged FMU through FMPy and libcosim in a venv (validate, FMU states,
# FMU vs CLI to the last digit, a co-simulation master loop, the quick start; the FMI 3.0
# FMU: validate, the quick start equal to the FMI 2.0 FMU bit for bit, its state round
# trip), then the
# C ABI under valgrind memcheck and a bounded (60 s) libFuzzer run of the C ABI.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
cargo run --release -p fmu-build
cargo build --release -p aerofin-cli
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/pip install --quiet --disable-pip-version-check fmpy libcosimpy matplotlib "dask[distributed]" pyarrow pytest control
FMU=target/fmu/AeroelasticFin.fmu
.venv/bin/fmpy validate "$FMU"
.venv/bin/python tests/fmpy_check.py "$FMU"
FMU3=target/fmu/AeroelasticFin-fmi3.fmu
.venv/bin/fmpy validate "$FMU3"
.venv/bin/python tests/fmi3_check.py "$FMU3" "$FMU"
.venv/bin/python examples/quickstart.py "$FMU3"
.venv/bin/python tests/fmu_vs_cli.py "$FMU" target/release/aerofin
.venv/bin/python tests/cosim_master.py "$FMU" target/release/aerofin
.venv/bin/python examples/quickstart.py "$FMU"
.venv/bin/python -m pytest -q tests/test_examples.py
bash tests/memcheck/run.sh
bash fuzz/run_ci.sh 60
