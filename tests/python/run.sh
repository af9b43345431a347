#!/usr/bin/env bash
# The Python cross-checks of polebench's ONNX import and export against onnxruntime.
#   tests/python/run.sh            (venv in target/py-venv, created and filled on first use)
# PYTHON=python3.11 picks the interpreter; POLEBENCH_PY_VENV=DIR the venv; POLEBENCH_BIN=F a
# prebuilt binary (otherwise `cargo build --release` builds target/release/polebench).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${POLEBENCH_PY_VENV:-$root/target/py-venv}"
now() { date +%s.%N; }
t0=$(now)
if [ ! -x "$venv/bin/python" ]; then
    "${PYTHON:-python3}" -m venv "$venv"
fi
"$venv/bin/pip" install -q --disable-pip-version-check -r "$here/requirements.txt"
t1=$(now)
if [ -z "${POLEBENCH_BIN:-}" ]; then
    (cd "$root" && cargo build --release --quiet)
fi
t2=$(now)
status=0
(cd "$here" && "$venv/bin/python" -m pytest -q -s -p no:cacheprovider .) || status=$?
t3=$(now)
awk -v a="$t0" -v b="$t1" -v c="$t2" -v d="$t3" 'BEGIN {
    printf "python cross-checks: pip %.1f s, cargo build %.1f s, pytest %.1f s\n", b - a, c - b, d - c }'
exit $status
