"""Shared fixtures: the repository's examples and the CLI binary built by `cargo build --release`
(or `cargo test --workspace --release`), whose JSON is the reference of the module's numbers."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"
SOFM = EXAMPLES / "sofm-6dof-normal.toml"
FUZZY = EXAMPLES / "fuzzy-3r.toml"
POINT_A = [15.94, -87.43, -2.62, 0, 90.06, 61.68]  # degrees, the SOFM paper's point A


def kinrel_bin() -> pathlib.Path:
    b = pathlib.Path(os.environ.get("KINREL_BIN", ROOT / "target" / "release" / "kinrel"))
    if not b.exists():
        pytest.fail(f"the CLI {b} is missing: build it with `cargo build --release -p kinrel-cli` (or set KINREL_BIN)")
    return b


def cli_json(*args: str):
    """Runs the CLI with `--json` and returns its document."""
    r = subprocess.run([str(kinrel_bin()), *args, "--json"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(kinrel_bin()), *args], capture_output=True, text=True, cwd=ROOT)


TIMINGS = {"seconds", "seconds_total", "a_time"}


def without_timings(v):
    """A document with its wall-clock times dropped (they differ run to run)."""
    if isinstance(v, dict):
        return {k: without_timings(x) for k, x in v.items() if k not in TIMINGS}
    if isinstance(v, list):
        return [without_timings(x) for x in v]
    return v


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    """Study paths are given as the CLI's tests give them, relative to the repository root."""
    monkeypatch.chdir(ROOT)
