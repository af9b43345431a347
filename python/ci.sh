#!/usr/bin/env bash
# CI for the Python module: make a virtualenv with maturin, pytest, gymnasium and numpy from
# PyPI (the versions pinned in requirements-ci.txt); build the CLI (the parity tests call it)
# and the abi3 wheel; install the wheel; run the pytest suite. Prints how long each part took.
# torch and stable-baselines3 are not installed, so their tests report themselves skipped.
#
#   python/ci.sh            (from anywhere; .ci/run calls it after `cargo test --release`)
#
# POLEBENCH_VENV chooses the virtualenv (default target/venv-python, inside the ignored target/);
# python/ is a member of the root workspace (one Cargo.lock, one target/, the same features for
# the shared crates), so the wheel's build reuses every crate `cargo test --release` compiled.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
venv="${POLEBENCH_VENV:-$root/target/venv-python}"
wheels="$root/target/wheels-python"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"

timed() {
    local what="$1"
    shift
    local t0
    t0=$(date +%s%N)
    "$@"
    report "$what" "$t0"
}

# "<what>: <seconds since t0 (ns)>", to a tenth of a second.
report() {
    local ds=$((($(date +%s%N) - $2) / 100000000))
    printf 'python ci: %-34s %4d.%d s\n' "$1" $((ds / 10)) $((ds % 10))
}

make_venv() {
    [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements-ci.txt"
}

build_cli() {
    cargo build --release --quiet --manifest-path "$root/Cargo.toml" --bin polebench
}

build_wheel() {
    rm -rf "$wheels"
    (cd "$here" && "$venv/bin/maturin" build --release --quiet --out "$wheels")
}

install_wheel() {
    "$venv/bin/pip" install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheels"/polebench-*.whl
}

run_pytest() {
    # From tests/ so that `import polebench` finds the installed wheel, not the source tree.
    (cd "$here/tests" && POLEBENCH_BIN="$CARGO_TARGET_DIR/release/polebench" \
        "$venv/bin/python" -m pytest -q -rs -p no:cacheprovider .)
}

total0=$(date +%s%N)
timed "virtualenv + PyPI packages" make_venv
timed "cargo build --release (CLI)" build_cli
timed "maturin build --release (wheel)" build_wheel
timed "pip install wheel" install_wheel
timed "pytest" run_pytest
report "total" "$total0"
