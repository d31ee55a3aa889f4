"""The documentation site: MkDocs Material over the pages in docs/, the README as its index, the
crate READMEs, the Python API from the docstrings (mkdocstrings), the Rust API (`cargo doc`) and
the tutorials (every example in examples/python, executed here from a folder of its own, with
its output and its figure).

    python3 scripts/docs.py build SITE    # build with warnings as errors (mkdocs --strict)
    python3 scripts/docs.py check SITE    # open it in headless Chromium: the index, an API page,
                                          # a tutorial and the Rust API render with their content

Every link of a page to a file of the repository resolves on the site: a crate README becomes
its page, any other file is copied beside the pages (under repo/). Needs: pip install mkdocs
mkdocs-material mkdocstrings-python, the fvsc package installed, cargo; `check` needs chromium."""
from __future__ import annotations

import contextlib
import functools
import http.server
import os
import pathlib
import re
import shutil
import socketserver
import subprocess
import sys
import threading
import urllib.parse
import urllib.request

ROOT = pathlib.Path(__file__).resolve().parents[1]
SRC = ROOT / "target" / "docs_src"  # mkdocs.yml's docs_dir
CRATES = ["puma-dyn", "fvsc-core", "fvsc-sim", "fvsc-cli", "fvsc-link", "fvsc-pil", "fvsc-py"]
#: The Python modules of the API reference, in order.
MODULES = ["fvsc", "fvsc.simulation", "fvsc.control", "fvsc.reference", "fvsc.disturbance", "fvsc.fuzzy",
           "fvsc.study", "fvsc.tuning", "fvsc.compare", "fvsc.data"]
#: The compiled classes and the exceptions (fvsc._fvsc), documented after the modules.
COMPILED = ["Robot", "FvscError", "ArgumentError", "ShapeError", "NonFiniteError", "UrdfError", "DynamicsError",
            "SimulationDiverged", "FuzzyError", "FisError", "ControlError", "PilError"]
LINK = re.compile(r"(\]\()([^)#\s]+)(#[^)\s]*)?(\))")


def site_path(repo_path: str) -> str:
    """Where the file at ``repo_path`` (relative to the repository) is on the site."""
    p = pathlib.PurePosixPath(repo_path)
    if p.parts[:1] == ("docs",):
        return str(pathlib.PurePosixPath(*p.parts[1:]))
    if p.name == "README.md" and len(p.parts) == 3 and p.parts[0] == "crates":
        return f"crates/{p.parts[1]}.md"
    if str(p) == "README.md":
        return "index.md"
    if str(p).rstrip("/") == "examples/python":
        return "tutorials.md"
    return f"repo/{p}"


def rewrite(text: str, page_repo_path: str) -> str:
    """``text`` (the page at ``page_repo_path``) with its relative links made the site's."""
    here = pathlib.PurePosixPath(page_repo_path).parent
    page_site = pathlib.PurePosixPath(site_path(page_repo_path)).parent

    def fix(m: re.Match) -> str:
        target = m.group(2)
        if re.match(r"^[a-z]+:", target) or target.startswith("/"):
            return m.group(0)
        repo = os.path.normpath(str(here / target))
        if repo.startswith(".."):
            raise SystemExit(f"{page_repo_path}: link {target!r} leaves the repository")
        if not (ROOT / repo).exists():
            raise SystemExit(f"{page_repo_path}: link {target!r} points at nothing ({repo})")
        dest = site_path(repo)
        if dest.startswith("repo/"):
            copy = SRC / dest
            copy.parent.mkdir(parents=True, exist_ok=True)
            if (ROOT / repo).is_file():
                shutil.copyfile(ROOT / repo, copy)
        rel = os.path.relpath(dest, str(page_site) or ".")
        return f"{m.group(1)}{rel}{m.group(3) or ''}{m.group(4)}"

    return LINK.sub(fix, text)


# The tutorials' order on the page (any other example follows, by name).
TUTORIALS = ["each_law", "fis_controller_surface", "monte_carlo", "dask_study", "fair_comparison",
             "mujoco_puma", "dynamics_vs_pinocchio"]


def tutorials() -> str:
    """The tutorials page: every example run here, its docstring, code, output and figure."""
    out = SRC / "tutorials"
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# Tutorials", "",
             "Every script of `examples/python`, run when this site was built, from a folder of its own "
             "(the files it reads come from the installed package, `fvsc.data`). The test command runs each "
             "one the same way.", ""]
    env = dict(os.environ, MPLBACKEND="Agg")
    scripts = sorted((ROOT / "examples" / "python").glob("*.py"), key=lambda p: (
        TUTORIALS.index(p.stem) if p.stem in TUTORIALS else len(TUTORIALS), p.stem))
    for script in scripts:
        work = out / script.stem
        shutil.rmtree(work, ignore_errors=True)
        work.mkdir()
        shutil.copy(script, work / script.name)
        run = subprocess.run([sys.executable, script.name, "."], cwd=work, env=env, capture_output=True, text=True,
                             timeout=900)
        if run.returncode != 0:
            raise SystemExit(f"examples/python/{script.name} failed:\n{run.stdout}\n{run.stderr}")
        text = script.read_text()
        doc = text.split('"""')[1].strip()
        title = script.stem.replace("_", " ")
        lines += [f"## {title}", "", doc.split("\n\n")[0], "", f"```python\n{text.rstrip()}\n```", ""]
        if run.stdout.strip():
            shown = run.stdout.strip().splitlines()
            shown = shown[:40] + (["…"] if len(shown) > 40 else [])
            lines += ["Output:", "", "```text", *shown, "```", ""]
        for fig in sorted(work.glob("*.png")):
            lines += [f"![{title}](tutorials/{script.stem}/{fig.name})", ""]
        (work / script.name).unlink()
        for extra in work.iterdir():  # what the page does not show (a report's folder) stays out of the site
            if extra.suffix != ".png":
                shutil.rmtree(extra) if extra.is_dir() else extra.unlink()
    return "\n".join(lines)


def api_python() -> str:
    lines = ["# Python API", "",
             "Generated from the docstrings of the installed package (mkdocstrings). Arrays are numpy "
             "float64; joints are numbered from 0; every error is an `fvsc.FvscError` (a `ValueError`).", ""]
    # The package's front page, then each module; the compiled classes and errors last.
    lines += ["## `fvsc`", "", "::: fvsc", "    options:", "      members: false", ""]
    for m in MODULES[1:]:
        lines += [f"## `{m}`", "", f"::: {m}", ""]
    lines += ["## `fvsc.Robot` and the errors", ""]
    for name in COMPILED:  # one directive each: a members filter would also filter their members
        lines += [f"::: fvsc.{name}", ""]
    return "\n".join(lines)


def api_rust() -> str:
    rows = [f"| [`{c.replace('-', '_')}`](../rust/{c.replace('-', '_')}/index.html) | "
            f"the crate's README is its front page |" for c in CRATES if c != "fvsc-py"]
    return "\n".join(["# Rust API", "",
                      "`cargo doc --workspace --no-deps` of this commit, copied into the site "
                      "(`cargo doc --open` shows the same locally).", "",
                      "| crate | |", "| --- | --- |", *rows, ""])


def build(site: pathlib.Path) -> None:
    shutil.rmtree(SRC, ignore_errors=True)
    shutil.copytree(ROOT / "docs", SRC)
    for page in sorted((ROOT / "docs").glob("*.md")):
        rel = f"docs/{page.name}"
        (SRC / page.name).write_text(rewrite(page.read_text(), rel))
    (SRC / "index.md").write_text(rewrite((ROOT / "README.md").read_text(), "README.md"))
    (SRC / "crates").mkdir(exist_ok=True)
    for c in CRATES:
        rel = f"crates/{c}/README.md"
        (SRC / "crates" / f"{c}.md").write_text(rewrite((ROOT / rel).read_text(), rel))
    (SRC / "tutorials.md").write_text(tutorials())
    (SRC / "api").mkdir(exist_ok=True)
    (SRC / "api" / "python.md").write_text(api_python())
    (SRC / "api" / "rust.md").write_text(api_rust())
    env = dict(os.environ, RUSTDOCFLAGS="-D warnings")
    subprocess.run(["cargo", "doc", "--workspace", "--no-deps", "--quiet"], cwd=ROOT, env=env, check=True,
                   timeout=1800)
    shutil.copytree(ROOT / "target" / "doc", SRC / "rust")
    subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--clean", "-f", str(ROOT / "mkdocs.yml"),
                    "-d", str(site.resolve())], cwd=ROOT, check=True, timeout=900)
    print(f"built {site}")


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args: object) -> None:
        pass


class _Server(socketserver.ThreadingMixIn, socketserver.TCPServer):
    daemon_threads = True

    def handle_error(self, request: object, client_address: object) -> None:
        # A browser that closes a connection early (it has what it needs) is not an error.
        if not isinstance(sys.exc_info()[1], (ConnectionResetError, BrokenPipeError)):
            super().handle_error(request, client_address)


@contextlib.contextmanager
def serve(site: pathlib.Path):
    """The site on a loopback port, for the lifetime of the block."""
    handler = functools.partial(_Quiet, directory=str(site))
    with _Server(("127.0.0.1", 0), handler) as httpd:
        t = threading.Thread(target=httpd.serve_forever, daemon=True)
        t.start()
        try:
            yield f"http://127.0.0.1:{httpd.server_address[1]}"
        finally:
            httpd.shutdown()
            t.join(10)


def dom(url: str) -> str:
    """The DOM of ``url`` after headless Chromium renders it (its scripts run)."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("chromium is not installed (apt-get install chromium)")
    with contextlib.ExitStack() as stack:
        import tempfile

        profile = stack.enter_context(tempfile.TemporaryDirectory())
        run = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                              f"--user-data-dir={profile}", "--virtual-time-budget=5000", "--dump-dom", url],
                             capture_output=True, text=True, timeout=120)
    if run.returncode != 0:
        raise SystemExit(f"chromium failed on {url}: {run.stderr[-2000:]}")
    return run.stdout


def check(site: pathlib.Path) -> None:
    want = {
        "": ["Two commands", "Python quick start", "Rust quick start", "md-nav"],
        "api/python/": ["fvsc.simulation.simulate", "control_dt", "fvsc.fuzzy.Engine", "out_of_range",
                         "end_effector_placement", "SimulationDiverged"],
        "tutorials/": ["fis controller surface", "fis_controller_surface/fis_controller_surface.png", "dask study",
                       "fair comparison", "the cluster's rows equal the local rows"],
        "paper/": ["The paper", "<table"],
        "rust/fvsc_sim/index.html": ["fvsc-sim", "ScenarioSpec"],
    }
    with serve(site) as base:
        for path, needles in want.items():
            text = dom(f"{base}/{path}")
            missing = [n for n in needles if n not in text]
            if missing:
                raise SystemExit(f"{path or 'index'}: rendered without {missing}")
            # Every image of the page is there (a PNG the server gives).
            images = re.findall(r'<img[^>]* src="([^"]+)"', text)
            for src in images:
                url = urllib.parse.urljoin(f"{base}/{path}", src)
                with urllib.request.urlopen(url, timeout=30) as r:
                    if r.status != 200 or not r.read(8).startswith(b"\x89PNG"):
                        raise SystemExit(f"{path}: image {src} does not load")
            print(f"{path or 'index'}: rendered ({len(text)} characters of DOM, {len(images)} images load)")


def main() -> int:
    if len(sys.argv) != 3 or sys.argv[1] not in ("build", "check"):
        print(__doc__, file=sys.stderr)
        return 2
    site = pathlib.Path(sys.argv[2])
    (build if sys.argv[1] == "build" else check)(site)
    return 0


if __name__ == "__main__":
    sys.exit(main())
