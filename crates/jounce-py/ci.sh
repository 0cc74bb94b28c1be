#!/usr/bin/env bash
# The Python bindings' CI: a venv with maturin, numpy, scipy, pytest, python-control and pandas
# (from PyPI), the package built in release mode into the workspace's target dir (where the
# library compiled by `cargo test --release --workspace` can be reused), installed, and the
# pytest suite run. The CLI JSON-equality tests use target/release/jounce (built by the tests
# before this script in .ci/run; skipped with the reason printed when absent).
#
#   bash crates/jounce-py/ci.sh            # from anywhere; JOUNCE_PY_VENV overrides the venv
#   bash crates/jounce-py/ci.sh --prebuilt target/release/lib_native.so
#
# --prebuilt (what .ci/run uses) skips maturin: it installs the extension module that
# `cargo build --release --workspace --all-targets --features jounce-py/extension-module` made,
# with the package's Python sources, into the venv's site-packages — the same files the wheel
# holds (python/jounce/* and jounce/_native.abi3.so). maturin would compile the crate again: it
# builds one package, for which cargo resolves other features than for the workspace, and so
# recompiles the library (minutes on 2 cores).
set -euo pipefail
PREBUILT=""
if [ "${1:-}" = "--prebuilt" ]; then
  PREBUILT="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"
  [ -f "$PREBUILT" ] || { echo "ci.sh: --prebuilt $2: no such file (build it first)"; exit 2; }
fi
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
VENV="${JOUNCE_PY_VENV:-$ROOT/target/py-venv}"
start=$(date +%s)

echo "== python bindings: venv $VENV"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
if [ -n "$PREBUILT" ]; then
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check numpy scipy pytest control pandas
else
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check \
    "maturin>=1.9,<2" numpy scipy pytest control pandas
fi
echo "venv ready in $(( $(date +%s) - start )) s"

if [ -n "$PREBUILT" ]; then
  echo "== python bindings: install the prebuilt extension $PREBUILT"
  "$VENV/bin/python" -m pip uninstall -q -y jounce >/dev/null 2>&1 || true
  site="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["platlib"])')"
  rm -rf "$site/jounce"
  cp -r "$HERE/python/jounce" "$site/jounce"
  cp "$PREBUILT" "$site/jounce/_native.abi3.so"
else
  echo "== python bindings: build (release, abi3) and install"
  rm -rf "$ROOT/target/wheels/jounce-"*.whl
  (cd "$HERE" && "$VENV/bin/maturin" build --release --locked -q -o "$ROOT/target/wheels" \
    --interpreter "$VENV/bin/python")
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps \
    "$ROOT"/target/wheels/jounce-*.whl
fi
echo "installed in $(( $(date +%s) - start )) s"

echo "== python bindings: pytest"
cd "$HERE"
# `import jounce` is the installed wheel (the sources sit in python/, not on the path).
JOUNCE_CLI="${JOUNCE_CLI:-$ROOT/target/release/jounce}" \
  "$VENV/bin/python" -m pytest -q -rs tests
echo "python bindings: $(( $(date +%s) - start )) s in all"
