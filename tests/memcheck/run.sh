#!/usr/bin/env bash
# Memory check of the FMU's C ABI (issue 6, item 3): builds the release shared library and
# the C host harness (tests/memcheck/harness.c), and runs the harness under valgrind
# memcheck. Passes only with 0 errors and 0 definitely or indirectly lost bytes
# (still-reachable and possibly-lost blocks of the Rust runtime are not errors).
#
#   bash tests/memcheck/run.sh [ROUNDS]     (default 10 rounds; installs valgrind if missing)
#
# The valgrind log is written to target/memcheck/valgrind.log; its summary lines are
# printed at the end.
set -euo pipefail
cd "$(dirname "$0")/../.."
rounds="${1:-10}"
if ! command -v valgrind >/dev/null; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq valgrind >/dev/null
fi
cargo build --release --workspace --lib
mkdir -p target/memcheck
cc -std=c99 -O1 -g -Wall -Wextra -Werror -o target/memcheck/harness tests/memcheck/harness.c -ldl
guid=$(grep -o 'guid="[^"]*"' modelDescription/modelDescription.xml | head -1 | cut -d'"' -f2)
started=$(date +%s)
status=0
valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite,indirect \
    --errors-for-leak-kinds=definite,indirect --error-exitcode=99 \
    --log-file=target/memcheck/valgrind.log \
    target/memcheck/harness target/release/libaerofin.so "$guid" "$rounds" || status=$?
echo "memcheck: ${rounds} rounds in $(( $(date +%s) - started )) s under valgrind (exit ${status})"
grep -E "ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|still reachable|in use at exit|total heap usage" \
    target/memcheck/valgrind.log | sed 's/^==[0-9]*== //'
if [ "$status" -ne 0 ]; then
    echo "memcheck FAILED (see target/memcheck/valgrind.log)" >&2
    exit 1
fi
