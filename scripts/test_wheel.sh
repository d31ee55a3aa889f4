#!/usr/bin/env bash
# The wheel installs and runs without a Rust toolchain: a fresh venv, no cargo/rustc on PATH,
# the wheel from `maturin build` (no compiler is reachable, so pip cannot fall back to building
# from source), then the README's Python example and `python -m fvsc reproduce`.
# Usage: [PYTHON=python3.9] scripts/test_wheel.sh target/wheels/fvsc-*.whl
set -euo pipefail
python="${PYTHON:-python3}"
wheel="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$python" -m venv "$work/venv"
# The venv's own bin plus the system's, never ~/.cargo/bin.
clean_path="$work/venv/bin:/usr/local/bin:/usr/bin:/bin"
run() { env -i HOME="$work" PATH="$clean_path" MPLBACKEND=Agg "$@"; }
if run sh -c 'command -v cargo || command -v rustc'; then
  echo "a Rust toolchain is reachable from the clean PATH" >&2; exit 1
fi
run python -m pip install --quiet --disable-pip-version-check --only-binary :all: numpy matplotlib
run python -m pip install --quiet --disable-pip-version-check --no-index --no-deps "$wheel"
# The README's main Python example (the block that simulates), exactly as written.
python3 - "$root/README.md" "$work/example.py" <<'PY'
import sys
text = open(sys.argv[1]).read()
blocks = [b.split("```", 1)[0] for b in text.split("```python\n")[1:]]
main = [b for b in blocks if "fvsc.simulate(" in b]
assert main, "no README block calls fvsc.simulate"
open(sys.argv[2], "w").write(main[0])
PY
(cd "$work" && run python example.py)
test -s "$work/run.csv"
(cd "$work" && run python -m fvsc reproduce --json reproduce.json > reproduce.txt)
test -s "$work/reproduce.json"
grep -q "pd_fvsc" "$work/reproduce.txt"
echo "wheel $(basename "$wheel"): installed and ran without Rust ($(run python -c 'import sys; print(sys.version.split()[0])'))"
