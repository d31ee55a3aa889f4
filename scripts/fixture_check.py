"""Shared by the fixture generators: write a fixture, or (--check) compare it with the committed one."""
import json
import pathlib


def same_numbers(a, b, path="$"):
    """Recursively compare JSON values: numbers to 1e-12 relative (absolute near 0), the
    `peer`/`peers` version strings ignored, everything else exactly."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{path}: keys differ"
        for k in a:
            same_numbers(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b)):
            same_numbers(x, y, f"{path}[{i}]")
    elif a is None or b is None:
        assert a is None and b is None, f"{path}: committed {b!r}, now {a!r}"
    elif isinstance(a, float) and isinstance(b, (int, float)):
        assert abs(a - b) <= 1e-12 * max(1.0, abs(a)), f"{path}: committed {b}, peers now give {a}"
    elif a != b and not (path.endswith(".peer") or path.endswith(".peers")):
        raise AssertionError(f"{path}: committed {b!r}, now {a!r}")


def emit(root: pathlib.Path, path: pathlib.Path, text: str, check: bool) -> None:
    """Write `text` to `path`, or with `check` assert the committed file says the same."""
    if check:
        committed = path.read_text()
        if path.suffix == ".json":
            same_numbers(json.loads(text), json.loads(committed))
        else:
            assert committed == text, f"{path} differs from what the generator makes"
        print(f"ok   {path.relative_to(root)}")
    else:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f"wrote {path.relative_to(root)}")
