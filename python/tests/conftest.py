"""Shared fixtures: the pamkit CLI binary (to compare the API against) and the virtual bench's
data, generated once per session by `pamkit calib synth`."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def cli_path() -> pathlib.Path:
    """The CLI built by `cargo build --release` (or PAMKIT_BIN)."""
    p = pathlib.Path(os.environ.get("PAMKIT_BIN", REPO / "target" / "release" / "pamkit"))
    if not p.exists():
        pytest.fail(f"the pamkit CLI is not at {p}: run `cargo build --release` or set PAMKIT_BIN")
    return p


@pytest.fixture(scope="session")
def cli():
    """Run the CLI with arguments; returns the completed process (check=True)."""
    exe = cli_path()

    def run(*args, cwd=None):
        return subprocess.run([str(exe), *map(str, args)], check=True, capture_output=True, text=True, cwd=cwd)

    return run


@pytest.fixture(scope="session")
def bench(tmp_path_factory, cli):
    """The virtual bench's CSV files (seed 1)."""
    d = tmp_path_factory.mktemp("bench")
    cli("calib", "synth", "--out", d / "bench")
    return d / "bench"
