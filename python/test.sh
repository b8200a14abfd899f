#!/usr/bin/env bash
# Build, install and test the Python package from a clean machine (Rust + Python >= 3.11 with pip).
#
#   bash python/test.sh          (from anywhere)
#
# Creates (or reuses) the virtual environment python/.venv with the pinned versions of
# python/requirements-dev.txt, builds the extension with maturin (cargo's target dir:
# python/target, kept between runs), installs it with `pip install ./python`, then runs
# ruff, mypy --strict (the package, a usage file, and a file that must fail) and pytest.
# Exits non-zero on the first failure.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
cd "$HERE"

PY="${PYTHON:-}"
if [ -z "$PY" ]; then
  for c in python3.11 python3.12 python3.13 python3; do
    if command -v "$c" >/dev/null 2>&1; then PY="$c"; break; fi
  done
fi
"$PY" -c 'import sys; assert sys.version_info >= (3, 11), sys.version' || {
  echo "python/test.sh: needs Python 3.11 or newer (set PYTHON=...)" >&2; exit 1; }

VENV="$HERE/.venv"
STAMP="$VENV/.requirements.sha256"
WANT="$( (cat requirements-dev.txt; "$PY" -c 'import sys; print(sys.version)') | sha256sum | cut -d' ' -f1)"
if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$STAMP" 2>/dev/null)" != "$WANT" ]; then
  echo "== python: creating $VENV"
  rm -rf "$VENV"
  "$PY" -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r requirements-dev.txt
  echo "$WANT" > "$STAMP"
fi
export PATH="$VENV/bin:$PATH"

echo "== python: build and install (pip install ./python; a release build of the core and the binding, about 3 minutes on 2 cores the first time, silent)"
rm -f noisefield/_native*.so   # never ship a stray development build
python -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps \
  --force-reinstall "$HERE"

echo "== python: cargo fmt --check, clippy (the binding crate)"
cargo fmt --manifest-path "$HERE/Cargo.toml" -- --check
PYO3_PYTHON="$VENV/bin/python" cargo clippy -q --release --manifest-path "$HERE/Cargo.toml" -- -D warnings

echo "== python: ruff"
ruff check .
ruff format --check .
ruff check --config pyproject.toml ../bench/python_speed.py ../bench/dask_zarr.py
ruff format --check --config pyproject.toml ../bench/python_speed.py ../bench/dask_zarr.py

echo "== python: mypy --strict"
mypy --strict noisefield tests/typecheck/usage_ok.py
# Every line marked `# E:` in usage_bad.py must be reported.
bad_out="$(mypy --strict tests/typecheck/usage_bad.py 2>&1 || true)"
want_lines="$(grep -n '# E:' tests/typecheck/usage_bad.py | cut -d: -f1)"
for n in $want_lines; do
  if ! grep -q "usage_bad.py:$n: error" <<<"$bad_out"; then
    echo "mypy did not flag tests/typecheck/usage_bad.py:$n" >&2
    echo "$bad_out" >&2
    exit 1
  fi
done

echo "== python: pytest"
# Run from tests/ with the installed package (not the source tree) on sys.path.
cd "$HERE/tests"
pytest -q -p no:cacheprovider --rootdir "$HERE" -c "$HERE/pyproject.toml" "$HERE/tests"
