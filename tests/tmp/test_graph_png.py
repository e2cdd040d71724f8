"""The planning graph's drawing is the same bytes in every process (hash seeds differ)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DRAW = (
    "import sys; from tmp.cli import main; "
    "sys.exit(main(['graph', 'tasks/table.yaml', '--format', 'png', '--out', sys.argv[1]]))"
)


def test_the_table_graph_png_does_not_depend_on_the_hash_seed(tmp_path):
    pictures = []
    for seed in ("1", "2"):
        out = tmp_path / f"graph_{seed}.png"
        env = {**os.environ, "PYTHONHASHSEED": seed}
        subprocess.run(
            [sys.executable, "-c", DRAW, str(out)],
            cwd=ROOT,
            env=env,
            check=True,
            capture_output=True,
        )
        pictures.append(out.read_bytes())
    assert pictures[0] == pictures[1]
