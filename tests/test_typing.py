"""The typed example (tests/typed_example.py) runs: the types that `mypy --strict` checks
there against the stubs are what the calls give at run time (scripts/test.sh runs mypy
and stubtest; this test runs the code)."""

from pathlib import Path

import typed_example


def test_typed_example_runs(tmp_path: Path) -> None:
    typed_example.main(tmp_path)
