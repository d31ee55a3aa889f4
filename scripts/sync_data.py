"""Copies the package data (python/fvsc/data) from where the repository keeps each file, and
writes the FCL form of the 49-rule table with fvsc's FCL writer (``Engine.to_fcl``; the
fuzzylite 6 tool's FCL rounds parameters to three decimals, so 1/3 would not survive). The
test command checks that the FCL file reads back to the .fis engine, and that fuzzylite reads
it.

    python3 scripts/sync_data.py            # rewrite python/fvsc/data
    python3 scripts/sync_data.py --check    # exit 1 unless every file is what this writes

Needs: the fvsc package installed (the FCL file)."""
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT / "python/fvsc/data"
COPIES = {
    "puma560.urdf": "crates/puma-dyn/data/puma560.urdf",
    "fsmc49.fis": "tests/fixtures/fis/fsmc49.fis",
    "paper.toml": "crates/fvsc-sim/scenarios/paper.toml",
    "robustness.toml": "crates/fvsc-sim/scenarios/robustness.toml",
    "compare.toml": "crates/fvsc-sim/scenarios/compare.toml",
}


def fcl(fis_text: str) -> bytes:
    import fvsc

    return fvsc.fuzzy.Engine.from_fis(fis_text, integration="exact").to_fcl().encode()


def main() -> int:
    check = "--check" in sys.argv[1:]
    want = {name: (ROOT / src).read_bytes() for name, src in COPIES.items()}
    want["fsmc49.fcl"] = fcl(want["fsmc49.fis"].decode())
    stale = []
    for name, data in want.items():
        dst = DATA / name
        if check:
            if not dst.exists() or dst.read_bytes() != data:
                stale.append(name)
        else:
            dst.write_bytes(data)
    if stale:
        print(f"python/fvsc/data is stale ({', '.join(stale)}): run python3 scripts/sync_data.py", file=sys.stderr)
        return 1
    print("python/fvsc/data: " + ("current" if check else "written") + f" ({len(want)} files)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
