#!/usr/bin/env bash
# The wheel installs and runs without a Rust toolchain: a fresh venv, no cargo/rustc on PATH,
# the wheel from `maturin build` (no compiler is reachable, so pip cannot fall back to building
# from source), then the README's Python example, the `fvsc` command it installs (`--version`,
# `reproduce`, the same as `python -m fvsc`) and, with EXAMPLES=1, a study of the packaged
# robustness.toml and every example copied alone into a folder outside the checkout (after the
# examples' extra: pin, example-robot-data, MuJoCo, Dask, Optuna, pandas, pyarrow, SciPy).
# Usage: [PYTHON=python3.9] [EXAMPLES=1] scripts/test_wheel.sh target/wheels/fvsc-*.whl
set -euo pipefail
python="${PYTHON:-python3}"
wheel="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$python" -m venv "$work/venv"
# The venv's own bin plus the system's, never ~/.cargo/bin.
clean_path="$work/venv/bin:/usr/local/bin:/usr/bin:/bin"
# pip's cache is the machine's (the downloads are the same), everything else is fresh.
cache="$(python3 -m pip cache dir 2>/dev/null || echo "$work/.cache")"
run() { env -i HOME="$work" PATH="$clean_path" PIP_CACHE_DIR="$cache" MPLBACKEND=Agg "$@"; }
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
# The command the wheel installs: the Rust command line, the same as python -m fvsc.
version="$(run python -c 'import fvsc; print(fvsc.__version__)')"
test "$(run fvsc --version)" = "fvsc $version"
test "$(run python -m fvsc --version)" = "fvsc $version"
(cd "$work" && run fvsc reproduce > reproduce_cli.txt)
cmp "$work/reproduce.txt" "$work/reproduce_cli.txt"
if [ "${EXAMPLES:-0}" = 1 ]; then
  run python -m pip install --quiet --disable-pip-version-check --only-binary :all: pandas==3.1.2 pyarrow==26.0.1 \
    "dask[distributed]==2026.11.0" optuna==5.1.0 scipy==1.17.1 pin==4.1.0 example-robot-data==6.0.0 mujoco==4.1.0
  robustness="$(run python -c 'import fvsc.data as d; print(d.path("robustness.toml"))')"
  (cd "$work" && run fvsc study "$robustness" --out robustness.parquet > study.txt 2> study.err)
  test -s "$work/robustness.parquet"
  grep -q "250 runs (50 points)" "$work/study.txt"
  grep -q "runs/s, elapsed .*, ETA" "$work/study.err"
  for example in "$root"/examples/python/*.py; do
    rm -rf "$work/example" && mkdir "$work/example" && cp "$example" "$work/example/"
    (cd "$work/example" && run python "$(basename "$example")" . > /dev/null)
    test -n "$(ls "$work"/example/*.png)"
  done
  echo "the packaged study and the $(ls "$root"/examples/python/*.py | wc -l) examples ran outside the checkout"
fi
echo "wheel $(basename "$wheel"): installed and ran without Rust ($(run python -c 'import sys; print(sys.version.split()[0])'))"
