"""Shared fixtures: the repository root, the shipped config and its schema, and a
Snakemake runner for end-to-end tests."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parent.parent
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


@pytest.fixture(scope="session")
def repo() -> Path:
    """Return the repository root."""
    return REPO


@pytest.fixture(scope="session")
def config(repo) -> dict:
    """The shipped config/config.yaml (do not modify: tests copy it)."""
    return yaml.safe_load((repo / "config" / "config.yaml").read_text())


@pytest.fixture(scope="session")
def schema(repo) -> dict:
    """The JSON schema that config.yaml is validated against."""
    return yaml.safe_load((repo / "workflow" / "schemas" / "config.schema.yaml").read_text())


def snakemake_env() -> dict[str, str]:
    """Return the environment of a Snakemake run: this interpreter's bin first on PATH.

    The rules call ``python -m lsq...`` from PATH, as ``make reproduce`` arranges.
    """
    bin_dir = str(Path(sys.executable).parent)
    return {**os.environ, "PATH": os.pathsep.join([bin_dir, os.environ.get("PATH", "")])}


def snakemake_command(workdir: Path, *args: str) -> list[str]:
    """Return the command line that runs the repository's Snakefile in ``workdir``.

    For runs that a test starts and signals itself (``subprocess.Popen`` with
    ``env=snakemake_env()``); targets go before ``--config``, which takes the rest.
    """
    return [str(SNAKEMAKE), "-s", str(REPO / "Snakefile"), "-d", str(workdir), *args]


def run_snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Run the repository's Snakefile in ``workdir`` with ``args``; return the process."""
    command = snakemake_command(workdir, *args)
    result = subprocess.run(command, capture_output=True, text=True, env=snakemake_env())
    if check and result.returncode != 0:
        raise AssertionError(f"snakemake failed:\n{result.stdout[-4000:]}\n{result.stderr[-8000:]}")
    return result
