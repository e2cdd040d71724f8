"""Shared fixtures and hypothesis profiles (``HYPOTHESIS_PROFILE``: dev or ci)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

ROOT = Path(__file__).resolve().parent.parent
TASKS = ROOT / "tasks"

settings.register_profile(
    "dev", max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "ci", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def tasks_dir() -> Path:
    return TASKS


@pytest.fixture(autouse=True)
def _private_motion_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch) -> None:
    """Every test's motion cache is a folder of the test session, never the user's."""
    monkeypatch.setenv("COASSEMBLY_CACHE", str(tmp_path_factory.getbasetemp() / "motion-cache"))
