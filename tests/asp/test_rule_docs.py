"""Every predicate of the shipped rule files is documented in doc.lp."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

RULES = Path(__file__).resolve().parents[2] / "asp" / "rules"
DOC = (RULES / "doc.lp").read_text()
DOCUMENTED = {
    name
    for line in DOC.splitlines()
    if line.startswith("%*!")
    for name in re.findall(r"([a-z_][A-Za-z0-9_]*)(?:\(|\s*(?:,|$))", line[3:])
}


def _predicates(path: Path) -> set[str]:
    code = "\n".join(line.split("%")[0] for line in path.read_text().splitlines())
    code = re.sub(r'"[^"]*"', '""', code)
    return set(re.findall(r"\b([a-z_][A-Za-z0-9_]*)\(", code)) - {"not"}


@pytest.mark.parametrize(
    "path", sorted(p for p in RULES.glob("*.lp") if p.name != "doc.lp"), ids=lambda p: p.name
)
def test_every_predicate_is_documented(path: Path) -> None:
    assert _predicates(path) <= DOCUMENTED, sorted(_predicates(path) - DOCUMENTED)
    # and the scan finds something, so the test can fail
    assert _predicates(path)
