"""The ``--scene FILE`` option of the benchmark scripts that schedule, rank or solve.

Its default is ``scenes/fixture_any.yaml``: the scheduling studies measure every non-flat
element as a possible anchor, as the figures in BENCHMARKS.md were; pass
``--scene scenes/default.yaml`` for the default cell's fixture (which holds only the
table's P and the shelf's P_top). A relative path is taken from the repository, as the
scripts take the tasks.
"""

from __future__ import annotations

import argparse
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENE = "scenes/fixture_any.yaml"
"""str: The default ``--scene``, relative to the repository: every element may be the anchor."""


def add_scene_option(ap: argparse.ArgumentParser) -> None:
    """Add ``--scene FILE`` (default :data:`SCENE`) to ``ap``."""
    # Every element may be the anchor by default, as BENCHMARKS.md's figures were measured.
    ap.add_argument(
        "--scene",
        default=SCENE,
        metavar="FILE",
        help="scene file, relative to the repository (default: %(default)s, every non-flat "
        "element a possible anchor, as BENCHMARKS.md measured; scenes/default.yaml for the "
        "default cell's fixture)",
    )


def scene_path(args: argparse.Namespace) -> Path:
    """The ``--scene`` file as a path (a relative one from the repository)."""
    return ROOT / args.scene
