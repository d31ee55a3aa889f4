"""``fvsc`` and ``python -m fvsc``: the Rust command line (``crates/fvsc-cli``, the same code as
the ``fvsc`` binary) run inside the extension module, with every subcommand (``reproduce``,
``simulate``, ``study``, ``compare``, ``codegen``, ``pil``) and ``--version``. ``fvsc --help``
lists them; ``fvsc SUBCOMMAND --help`` gives each one's options.

Ctrl-C stops a run at its next control instant (exit code 130)."""
from __future__ import annotations

import os
import sys
from typing import List, Optional


def main(argv: Optional[List[str]] = None) -> int:
    """Runs the command line on ``argv`` (default ``sys.argv[1:]``); returns its exit code."""
    from ._fvsc import _cli

    args = sys.argv[1:] if argv is None else list(argv)
    # The usage lines name the command the way it was called.
    prog = "python -m fvsc" if os.path.basename(sys.argv[0]) == "__main__.py" else "fvsc"
    sys.stdout.flush()
    try:
        return _cli([prog, *args], sys.executable)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
