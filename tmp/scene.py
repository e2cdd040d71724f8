"""The scene file: agents, build spots, zones, fixtures and the collaborative speed cap.

A scene is read once into a frozen :class:`Scene`. The zones follow from it, as in
``docs/scene-format.md``: ``storage``, one zone per build spot, and ``object`` (the
object area where the anchor sits).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from tmp.errors import SceneFileError

AGENT_KINDS = ("human", "robot")
DEFAULT_SCENE = Path(__file__).resolve().parent.parent / "scenes" / "default.yaml"


@dataclass(frozen=True)
class Agent:
    """One member of the team."""

    name: str
    kind: str  # "human" or "robot"


@dataclass(frozen=True)
class BuildSpot:
    """A fixture at the workstation where one element at a time is built."""

    name: str


@dataclass(frozen=True)
class Scene:
    """Everything the planner needs to know about the workcell."""

    name: str
    path: str
    agents: tuple[Agent, ...]
    build_spots: tuple[BuildSpot, ...]
    fixtures_hold: bool
    collaborative_tcp_speed: float
    raw: Any = None  # the parsed document, for the stages that read more of it
    robot_times: str = "nominal"  # "motion": robot durations measured (tmp.robot_times)
    symmetric_times: bool = False  # measured times rounded up over symmetry orbits

    @property
    def zones(self) -> tuple[str, ...]:
        """Storage, each build spot, and the object area."""
        return ("storage", *(s.name for s in self.build_spots), "object")


def _require(doc: dict[str, Any], key: str, path: str, where: str = "") -> Any:
    if key not in doc:
        raise SceneFileError(path, f"{where}{key}", "missing required field")
    return doc[key]


def load_scene(path: str | Path = DEFAULT_SCENE) -> Scene:
    """Read and validate a scene file.

    Raises
    ------
    SceneFileError
        When the file is missing, is not YAML, or a field is missing or wrong.
    """
    p = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneFileError(p, "", "no such file") from None
    except OSError as exc:
        raise SceneFileError(p, "", f"cannot read: {exc.strerror}") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f"line {mark.line + 1}" if mark is not None else ""
        raise SceneFileError(p, line, "not valid YAML") from None
    if not isinstance(doc, dict):
        raise SceneFileError(p, "", f"expected a mapping at the top, found {type(doc).__name__}")
    name = _require(doc, "scene", p)
    if not isinstance(name, str):
        raise SceneFileError(p, "scene", "expected a string")
    agents_doc = _require(doc, "agents", p)
    if not isinstance(agents_doc, list) or not agents_doc:
        raise SceneFileError(p, "agents", "expected a non-empty list")
    agents: list[Agent] = []
    for i, a in enumerate(agents_doc):
        where = f"agents[{i}]"
        if not isinstance(a, dict):
            raise SceneFileError(p, where, "expected a mapping with name and kind")
        an = _require(a, "name", p, where + ".")
        ak = _require(a, "kind", p, where + ".")
        if not isinstance(an, str) or not an:
            raise SceneFileError(p, where + ".name", "expected a non-empty string")
        if ak not in AGENT_KINDS:
            raise SceneFileError(
                p, where + ".kind", f"expected one of {', '.join(AGENT_KINDS)}, found {ak!r}"
            )
        if an in AGENT_KINDS:
            raise SceneFileError(
                p, where + ".name", f"{an!r} is an agent kind; give the agent its own name"
            )
        if any(x.name == an for x in agents):
            raise SceneFileError(p, where + ".name", f"duplicate agent {an!r}")
        agents.append(Agent(an, ak))
    if not any(a.kind == "robot" for a in agents):
        raise SceneFileError(p, "agents", "a scene needs at least one robot")
    if not any(a.kind == "human" for a in agents):
        raise SceneFileError(p, "agents", "a scene needs at least one human")
    spots_doc = _require(doc, "build_spots", p)
    if not isinstance(spots_doc, list):
        raise SceneFileError(p, "build_spots", "expected a list")
    spots: list[BuildSpot] = []
    for i, s in enumerate(spots_doc):
        where = f"build_spots[{i}]"
        sn = s.get("name") if isinstance(s, dict) else None
        if not isinstance(sn, str) or not sn:
            raise SceneFileError(p, where + ".name", "expected a non-empty string")
        if sn in ("storage", "object") or any(x.name == sn for x in spots):
            raise SceneFileError(p, where + ".name", f"{sn!r} is already a zone name")
        spots.append(BuildSpot(sn))
    fixtures = doc.get("fixtures_hold", False)
    if not isinstance(fixtures, bool):
        raise SceneFileError(p, "fixtures_hold", "expected true or false")
    speed = doc.get("collaborative_tcp_speed", 0.25)
    if isinstance(speed, bool) or not isinstance(speed, int | float) or speed <= 0:
        raise SceneFileError(p, "collaborative_tcp_speed", "expected a positive number (m/s)")
    return Scene(name, p, tuple(agents), tuple(spots), fixtures, float(speed), doc)
