#!/usr/bin/env bash
# Runs every test of the project (the README's test command): the Rust workspace (unit
# tests, validation against physics.md (the project's physics specification, kept outside
# the repository), C-ABI dlopen tests, CLI tests, the bounded random-fin campaign, model-description
# drift, module layering, our numerics against the crates), then the packaged FMUs through
# FMPy and libcosim in a venv (validate, FMU states, FMU vs CLI to the last digit, a
# co-simulation master loop, the quick start; the FMI 3.0 FMU: validate, the quick start
# equal to the FMI 2.0 FMU bit for bit, its state round trip; the examples), the C ABI
# under valgrind memcheck and a bounded (60 s) libFuzzer run of the C ABI.
#
# Every artefact is built once. The two builds (the workspace's, then the fuzzer's
# instrumented one) run one after the other: side by side they took longer than in turn on
# this 2-core machine. The venv's packages download meanwhile; the unit tests, memcheck
# and then the random-fin campaign (a third of the tests' CPU) run beside the fuzz build;
# then every other stage runs at once, each in a lane of its own: the FMU checks followed
# by the examples and the 60 s fuzz run, beside the integration tests. Each lane's output
# is kept in target/test-logs/ and printed when it ends; the elapsed time of every stage is
# printed as it starts.
set -euo pipefail
cd "$(dirname "$0")/.."
logs=target/test-logs
mkdir -p "$logs"
started=$(date +%s)
stage() { echo "[$(($(date +%s) - started)) s] $*"; }

# Runs "$@" in the background with its output in $logs/$1.log; `join` waits for it.
declare -A lanes=()
lane() {
    local name=$1
    shift
    stage "start: $name"
    ("$@") >"$logs/$name.log" 2>&1 &
    lanes[$name]=$!
}
join() {
    local name=$1 status=0
    wait "${lanes[$name]}" || status=$?
    unset "lanes[$name]"
    stage "end: $name (exit $status)"
    sed "s/^/  $name | /" "$logs/$name.log"
    if [ "$status" -ne 0 ]; then
        echo "FAILED: $name (log: $logs/$name.log)" >&2
        exit "$status"
    fi
}

# On any exit, stop the lanes still running (and what they started).
stop_lanes() {
    for pid in "${lanes[@]}"; do
        pkill -TERM -P "$pid" 2>/dev/null || true
        kill "$pid" 2>/dev/null || true
    done
}
trap stop_lanes EXIT

venv() {
    if [ ! -x .venv/bin/python ]; then
        python3 -m venv .venv
    fi
    # no byte-compilation of every installed module (half the install's CPU): Python
    # compiles what the tests import, once
    .venv/bin/pip install --quiet --no-compile --disable-pip-version-check fmpy libcosimpy \
        matplotlib "dask[distributed]" pyarrow pytest control
}
lane venv venv

# Every test binary, the FMU packager and the CLI, with the workspace's feature set (the
# test processes build the library with it: nothing is compiled again later).
stage "build: cargo test --workspace --release --no-run, cargo build --release --workspace"
cargo test --workspace --release --no-run
cargo build --release --workspace
target/release/fmu-build
FMU=target/fmu/AeroelasticFin.fmu
FMU3=target/fmu/AeroelasticFin-fmi3.fmu

# The fuzzer's instrumented build, beside the unit tests and memcheck (single-threaded: it
# takes the share of the cores the build leaves). Three memcheck rounds: the first (the
# default mesh, the flutter outputs) and two of the repeated one (the standalone command
# runs ten).
lane fuzz-build bash fuzz/run_ci.sh --build-only
lane memcheck bash tests/memcheck/run.sh 3
stage "cargo test --workspace --release --lib --doc"
cargo test --workspace --release --lib
cargo test --workspace --release --doc
# The campaign binary's two tests next, in a lane of their own: the fuzz build ends on one
# core (the instrumented library is one codegen unit), and the campaign takes the other.
campaign=(bounded_campaign regression_seeds_sample)
lane campaign cargo test --workspace --release --test fin_campaign
join fuzz-build

# Then the other lanes beside the integration tests (which skip the campaign's two).
lane fuzz bash fuzz/run_ci.sh 60
join venv
python_checks() {
    .venv/bin/fmpy validate "$FMU"
    .venv/bin/python tests/fmpy_check.py "$FMU"
    .venv/bin/fmpy validate "$FMU3"
    .venv/bin/python tests/fmi3_check.py "$FMU3" "$FMU"
    .venv/bin/python examples/quickstart.py "$FMU3"
    .venv/bin/python tests/fmu_vs_cli.py "$FMU" target/release/aerofin
    .venv/bin/python tests/cosim_master.py "$FMU" target/release/aerofin
    .venv/bin/python examples/quickstart.py "$FMU"
    .venv/bin/python -m pytest -q tests/test_examples.py
}
lane python python_checks
stage "cargo test --workspace --release --bins --test '*' (the campaign's two: lane campaign)"
cargo test --workspace --release --bins --test '*' -- "${campaign[@]/#/--skip=}"
join memcheck
join python
join campaign
join fuzz
stage "all tests passed"
