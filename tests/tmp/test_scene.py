"""Bad scene files end in one clear line naming the file and the field, exit 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from tmp.cli import main

ROOT = Path(__file__).resolve().parents[2]
PAIR = str(ROOT / "tasks" / "tiny" / "pair.yaml")


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("scene: x\nagents: []\nbuild_spots: []\n", "agents"),
        ("scene: x\nagents: [{name: ann, kind: cyborg}]\nbuild_spots: []\n", "agents[0].kind"),
        (
            "scene: x\nagents: [{name: human, kind: human}, {name: r, kind: robot}]\nbuild_spots: []\n",
            "agents[0].name",
        ),
        (
            "scene: x\nagents: [{name: a, kind: human}, {name: r, kind: robot}]\nbuild_spots: [{name: object}]\n",
            "build_spots[0].name",
        ),
        ("scene: [\n", "line"),
    ],
)
def test_bad_scene_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, field: str
) -> None:
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    assert main(["schedule", PAIR, "--scene", str(path), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and field in err[0]
