"""Shared fixtures: the repository, the `paratol` binary the Python results are compared
with, and a sub-grid of the IRSbot-2 (9 poses around the home pose) as a tolerance file."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def binary() -> pathlib.Path:
    """PARATOL_BIN, else the debug build `cargo test` leaves (never a silent skip)."""
    path = pathlib.Path(os.environ.get("PARATOL_BIN", REPO / "target" / "debug" / "paratol"))
    if not path.exists():
        pytest.fail(f"no paratol binary at {path}: build it (cargo build) or set PARATOL_BIN")
    return path


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(binary()), *args], capture_output=True, text=True, cwd=REPO)


@pytest.fixture(scope="session")
def subgrid(tmp_path_factory) -> pathlib.Path:
    """The IRSbot-2 of tolerances/irsbot2.yaml on x in {-100, -50, 0} mm, z in {-540,
    -515, -490} mm."""
    path = tmp_path_factory.mktemp("irsbot2") / "irsbot2_sub.yaml"
    path.write_text(
        f"extends: {REPO / 'tolerances' / 'irsbot2.yaml'}\n"
        "workspace:\n"
        "  prescribe:\n"
        "    x: {from: -100 mm, to: 0 mm, step: 50 mm}\n"
        "    z: {from: -540 mm, to: -490 mm, step: 25 mm}\n"
    )
    return path
