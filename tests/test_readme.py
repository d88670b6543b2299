"""The README's examples run as written (this is the README's doctest): every ```python
block (each on its own, in a fresh namespace) and every `montelux …` line of the ```sh
blocks, from a scratch folder that sees the project's `scenes/` as the project root does.
The build commands themselves (`make`, `pip`, `cargo`) are what runs these tests, so they
are not run again here."""

import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"^```(\w+)\n(.*?)^```", README, flags=re.S | re.M)
PYTHON = [code for lang, code in BLOCKS if lang == "python"]
SHELL = [
    line.split(" #")[0].strip()
    for lang, code in BLOCKS
    if lang == "sh"
    for line in code.splitlines()
    if line.strip().startswith("montelux")
]
# "about a minute on this machine, or it says what it costs": each example gets a bound
LIMIT_S = 150


def montelux_command():
    """The `montelux` console script of this environment (pip / maturin develop install it)."""
    exe = shutil.which("montelux", path=os.path.dirname(sys.executable)) or shutil.which("montelux")
    assert exe, "the montelux command is not installed in this environment (pip install . puts it on PATH)"
    return exe


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    (tmp_path / "scenes").symlink_to(ROOT / "scenes")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_readme_has_examples():
    assert len(PYTHON) >= 3 and len(SHELL) >= 10, (len(PYTHON), len(SHELL))


def test_every_block_is_run():
    """Every fenced block of the README is one that these tests run: a ```python block
    (whole) or a ```sh block (its `montelux` lines). A block in another language, or in
    none, would be skipped without a word; an indented example is no block at all."""
    fences = re.findall(r"^```(\S*)$", README, flags=re.M)
    assert len(fences) % 2 == 0, "an unclosed ``` fence"
    openings = fences[0::2]
    assert set(openings) <= {"python", "sh"}, openings
    assert len(openings) == len(BLOCKS) and fences[1::2] == [""] * len(BLOCKS)
    assert not re.search(r"^\s*>>> ", README, flags=re.M), "a >>> example in the README: make it a ```python block"


@pytest.mark.parametrize("index", range(len(PYTHON)))
def test_python_example_runs(index, workdir, capsys):
    code = PYTHON[index]
    start = time.monotonic()
    exec(compile(code, f"README.md python block {index + 1}", "exec"), {"__name__": "__readme__"})
    assert time.monotonic() - start < LIMIT_S


@pytest.mark.parametrize("line", SHELL)
def test_command_example_runs(line, workdir):
    args = shlex.split(line)
    start = time.monotonic()
    p = subprocess.run([montelux_command(), *args[1:]], capture_output=True, text=True, timeout=LIMIT_S)
    assert p.returncode == 0, f"{line}\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}"
    assert time.monotonic() - start < LIMIT_S


def test_the_python_command_is_the_rust_command():
    """`pip install` gives the same subcommands and flags as the Rust binary."""
    p = subprocess.run([montelux_command(), "--help"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0
    for sub in ["integrate", "quadrature", "convergence", "compare", "info", "demo", "render"]:
        assert re.search(rf"^\s+{sub}\b", p.stdout, flags=re.M), sub
    binary = ROOT / "target" / "release" / "montelux"
    if binary.exists():
        for sub in ["render", "integrate", "convergence"]:
            ours = subprocess.run(
                [montelux_command(), sub, "--help"], capture_output=True, text=True, timeout=60
            ).stdout
            theirs = subprocess.run([str(binary), sub, "--help"], capture_output=True, text=True, timeout=60).stdout
            assert ours == theirs, sub
    bad = subprocess.run([montelux_command(), "render", "--spp", "-4"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "must be a whole number ≥ 1, got -4" in bad.stderr
