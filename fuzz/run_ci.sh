#!/usr/bin/env bash
# Bounded fuzz run of the C ABI for CI (issue 6): installs cargo-fuzz from crates.io if
# missing, builds the `fmi_calls` target (libFuzzer, AddressSanitizer, debug assertions) and
# fuzzes for SECONDS (default 60) from the committed seeds (and the local, git-ignored corpus,
# if any). Fails on any finding
# (the crashing input is written to fuzz/artifacts/fmi_calls/).
#
#   bash fuzz/run_ci.sh [SECONDS]
#   bash fuzz/run_ci.sh --build-only     (install cargo-fuzz if missing and build; no run)
#
# Stable Rust only: RUSTC_BOOTSTRAP=1 lets cargo-fuzz pass its -Z flags (sanitizer) to the
# stable compiler. Cost on the 2-core machine: cargo-fuzz install about 2 min, the
# instrumented build about 5 min, then the run. See fuzz/README.md.
set -euo pipefail
cd "$(dirname "$0")"
seconds="${1:-60}"
if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked --version 0.13.2
fi
export RUSTC_BOOTSTRAP=1
mkdir -p corpus/fmi_calls artifacts/fmi_calls
cargo fuzz build --debug-assertions fmi_calls
if [ "$seconds" = "--build-only" ]; then
    exit 0
fi
log=artifacts/fmi_calls/ci.log
if ! cargo fuzz run --debug-assertions fmi_calls corpus/fmi_calls seeds -- \
    -max_total_time="$seconds" -max_len=4096 -timeout=60 -rss_limit_mb=6144 \
    -print_final_stats=1 >"$log" 2>&1; then
    tail -n 60 "$log"
    echo "fuzz: FINDING (input in fuzz/artifacts/fmi_calls/, log in $log)" >&2
    exit 1
fi
grep -E "^(Done|stat::number_of_executed_units|stat::peak_rss_mb|stat::new_units_added)|INITED|DONE" "$log"
echo "fuzz: ${seconds} s, no findings"
