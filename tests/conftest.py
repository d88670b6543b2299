"""Shared fixtures, and the one rule for test data outside the repository.

Tests that need the shared validation set (``../shared/scenes`` beside the project root,
or ``$MONTELUX_SHARED_SCENES``) take the ``shared`` fixture. In a plain clone it is absent:
those tests are skipped, and the run ends with one line saying how many and why. When
``MONTELUX_REQUIRE_SHARED`` is set (CI sets it), its absence fails them instead.
"""

import os
from pathlib import Path

import numpy as np
import pytest

SHARED_ROOT = Path(
    os.environ.get("MONTELUX_SHARED_SCENES") or Path(__file__).resolve().parents[2] / "shared" / "scenes"
)
_skipped_for_shared = []


def shared_required() -> bool:
    return os.environ.get("MONTELUX_REQUIRE_SHARED", "") not in ("", "0")


@pytest.fixture
def shared(request):
    """The shared validation set's root (a Path); skips or fails the test when it is absent."""
    if SHARED_ROOT.is_dir():
        return SHARED_ROOT
    if shared_required():
        pytest.fail(f"{SHARED_ROOT} is required (MONTELUX_REQUIRE_SHARED is set) but absent")
    _skipped_for_shared.append(request.node.nodeid)
    pytest.skip(f"needs {SHARED_ROOT} (absent)")


def pytest_terminal_summary(terminalreporter):
    if _skipped_for_shared:
        terminalreporter.write_line(
            f"{len(_skipped_for_shared)} tests skipped: they need the shared validation set {SHARED_ROOT}, "
            "absent in this clone (CI requires it: MONTELUX_REQUIRE_SHARED=1)"
        )


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
