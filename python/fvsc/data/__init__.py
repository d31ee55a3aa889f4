"""Files shipped with the package, so that examples and studies run outside the checkout::

    import fvsc.data
    robot = fvsc.Robot.from_urdf(fvsc.data.path("puma560.urdf"))
    engine = fvsc.fuzzy.Engine.from_fis(fvsc.data.path("fsmc49.fis"))

=================== ==========================================================================
``puma560.urdf``    the built-in PUMA 560's rigid bodies (``fvsc.Robot.puma560()`` adds the motors' armature)
``fsmc49.fis``      the paper's 49-rule fuzzy sliding-mode table (MATLAB Fuzzy Logic Toolbox)
``fsmc49.fcl``      the same table in IEC 61131-7 FCL (written by fuzzylite from the .fis)
``paper.toml``      the paper's scenario (``fvsc reproduce``'s default; ``fvsc.PAPER_TOML``)
``robustness.toml`` a Monte Carlo study of the plant (``fvsc study``)
``compare.toml``    a fair comparison (``fvsc compare``)
=================== ==========================================================================

They are byte for byte the files in the repository (``crates/puma-dyn/data``,
``tests/fixtures/fis``, ``crates/fvsc-sim/scenarios``), copied by ``scripts/sync_data.py`` and
checked by the test command."""
from __future__ import annotations

import pathlib
from typing import List

#: Every file, by name.
NAMES = ("puma560.urdf", "fsmc49.fis", "fsmc49.fcl", "paper.toml", "robustness.toml", "compare.toml")

__all__ = ["NAMES", "names", "path", "read_text"]


def names() -> List[str]:
    """The names of the files :func:`path` knows."""
    return list(NAMES)


def path(name: str) -> pathlib.Path:
    """The path of data file ``name`` (one of :data:`NAMES`); raises ``fvsc.FvscError`` (a
    ``ValueError``) naming the valid names for any other."""
    if name not in NAMES:
        from .. import FvscError

        raise FvscError(f"no data file named {name!r} (there are {', '.join(map(repr, NAMES))})")
    # The package is installed as files (wheels unpack): the resource is a real path.
    return pathlib.Path(__file__).resolve().parent / name


def read_text(name: str) -> str:
    """The UTF-8 text of data file ``name``."""
    return path(name).read_text(encoding="utf-8")
