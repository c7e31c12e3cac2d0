"""The documented routes: Snakemake called directly, bad configs refused before any job,
and the lock's coverage of every supported (Python, platform) pair."""

from __future__ import annotations

import copy
import importlib.util
import re
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest
import yaml
from packaging.markers import Marker

from lsq.run.plan import Plan, load_config_file
from lsq.validation import ConfigError
from tests import check_lock
from tests.conftest import REPO, keep_experiments, snakemake_env


def snakemake_in_process(workdir, *args, block: str | None = None):
    """Run Snakemake on the repository's Snakefile in this interpreter, in a subprocess,
    with the module ``block`` made unimportable (as on a Python without the packages)."""
    code = (
        "import sys\n"
        + (f"sys.modules[{block!r}] = None\n" if block else "")
        + "from snakemake.cli import main\n"
        + f"sys.argv = ['snakemake', '-s', {str(REPO / 'Snakefile')!r}, '-d', {str(workdir)!r},"
        + f" *{list(args)!r}]\n"
        + "main()\n"
    )
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=snakemake_env()
    )


def workdir_with(tmp_path, text: str):
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text(text)
    return tmp_path


def test_snakemake_without_the_packages_says_make_env(tmp_path):
    workdir = workdir_with(tmp_path, (REPO / "config" / "config.yaml").read_text())
    result = snakemake_in_process(workdir, "-n", "--config", "scale=smoke", block="hydra")
    out = result.stdout + result.stderr
    assert result.returncode != 0
    assert "make env" in out and "'hydra'" in out
    assert "Traceback" not in out
    assert not (workdir / "results").exists()


def test_jobs_run_the_interpreter_that_runs_snakemake(tmp_path, config):
    # one bandit and one giant-swing experiment, so the plan composes few configs
    config = keep_experiments(copy.deepcopy(config), ("bandit_random", "swing"))
    workdir = workdir_with(tmp_path, yaml.safe_dump(config, sort_keys=False))
    result = snakemake_in_process(workdir, "-n", "-p", "--config", "scale=smoke")
    assert result.returncode == 0, result.stderr[-2000:]
    commands = [line for line in result.stdout.splitlines() if " -m lsq." in line]
    assert commands
    assert all(sys.executable in line for line in commands)
    assert not any(line.lstrip().startswith("python ") for line in commands)


def test_a_repeated_key_is_refused_naming_it(tmp_path):
    text = (REPO / "config" / "config.yaml").read_text()
    # the second definition of a condition would silently replace the first
    text = text.replace(
        "      ls: [agent=ls]\n      ucb1_tuned: [agent=ucb1_tuned]\n      thompson:",
        "      ls: [agent=ls]\n      ucb1_tuned: [agent=ucb1_tuned]\n"
        "      ls: [agent=ucb1_tuned]\n      thompson:",
        1,
    )
    path = workdir_with(tmp_path, text) / "config" / "config.yaml"
    with pytest.raises(ConfigError, match=r"line \d+: key 'ls' is defined twice"):
        load_config_file(path)
    result = snakemake_in_process(tmp_path, "-n", "--config", "scale=smoke")
    assert result.returncode != 0
    assert "key 'ls' is defined twice" in result.stdout + result.stderr
    assert not (tmp_path / "results").exists()


def test_the_shipped_config_has_no_repeated_key():
    assert load_config_file(REPO / "config" / "config.yaml")["experiments"]


def claim_config(config: dict, **changes) -> dict:
    config = copy.deepcopy(config)
    config["claims"]["ls_q_learns_faster"].update(changes)
    return config


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"experiments": ["swing", "no_such_experiment"]}, "no_such_experiment"),
        ({"judge": "swing_learns_fastr"}, "judge='swing_learns_fastr' is not one of"),
        ({"target": "ls_qq"}, "target 'ls_qq' is not a condition of experiment 'swing'"),
        ({"baselines": ["q_egreedy", "q_sofmax"]}, "baselines 'q_sofmax'"),
    ],
)
def test_a_bad_claim_is_refused_before_any_job(config, changes, message):
    with pytest.raises(ConfigError, match=message):
        Plan(claim_config(config, **changes), "smoke", validate=False)


def test_a_bad_claim_stops_snakemake(tmp_path, config):
    bad = claim_config(config, judge="no_such_judge")
    workdir = workdir_with(tmp_path, yaml.safe_dump(bad, sort_keys=False))
    result = snakemake_in_process(workdir, "-n", "--config", "scale=smoke")
    assert result.returncode != 0
    assert "judge='no_such_judge'" in result.stdout + result.stderr


# --- environment.lock: markers, hashes and what a pair may download ---------------------


def test_lock_markers_are_evaluated_for_the_target_pair():
    pins = check_lock.read_lock(REPO / "environment.lock")
    names = {py: {p.name for p in check_lock.pins_for(pins, py, "linux_x86_64")} for py in
             ("3.11", "3.13")}  # fmt: skip
    assert "colorama" not in names["3.11"]  # sys_platform == 'win32' only
    assert "labmaze" in names["3.11"]
    assert "labmaze" not in names["3.13"]  # no wheel for 3.13 (requirements-overrides.txt)
    assert {"dm-control", "mujoco", "numpy"} <= names["3.13"]
    assert Marker("sys_platform == 'darwin'").evaluate(
        check_lock.marker_environment("3.12", "macos_arm64")
    )


def test_lock_pins_every_line_with_hashes(tmp_path):
    pins = check_lock.read_lock(REPO / "environment.lock")
    assert all(p.hashes for p in pins)
    bad = tmp_path / "bad.lock"
    bad.write_text("numpy==2.0.0\n")
    with pytest.raises(SystemExit, match="has no --hash"):
        check_lock.read_lock(bad)


def test_the_installer_make_env_uses_is_the_one_the_lock_pins():
    """make env installs uv from its pin in environment.lock; make lock resolves with the
    Makefile's UV_VERSION: the two must name one release."""
    makefile = (REPO / "Makefile").read_text()
    version = re.search(r"^UV_VERSION := (\S+)$", makefile, re.M).group(1)
    pins = {p.name: p for p in check_lock.read_lock(REPO / "environment.lock")}
    assert pins["uv"].text.startswith(f"uv=={version} ")
    assert "awk '/^uv==/" in makefile and "$(BIN)/uv pip install" in makefile


def test_the_environment_holds_its_packages_bytecode():
    """make env has uv compile the bytecode at install, as pip does: where
    PYTHONDONTWRITEBYTECODE is set, a .venv without it compiles every import of every job
    and test process from source (make test 14 min 59 s against 6 min 19 s)."""
    assert "--compile-bytecode" in (REPO / "Makefile").read_text()
    import pandas.core.frame

    assert Path(importlib.util.cache_from_source(pandas.core.frame.__file__)).exists()


def test_lock_check_tells_compiled_sdists_from_pure_ones(tmp_path):
    for name, members in (("pure", ["pure/setup.py", "pure/pure/__init__.py"]),
                          ("compiled", ["compiled/setup.py", "compiled/src/fast.cc"])):  # fmt: skip
        for member in members:
            (tmp_path / member).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / member).write_text("")
        with tarfile.open(tmp_path / f"{name}-1.0.tar.gz", "w:gz") as archive:
            archive.add(tmp_path / name, arcname=name)
    assert check_lock.compiled_sources(tmp_path / "pure-1.0.tar.gz") == []
    assert check_lock.compiled_sources(tmp_path / "compiled-1.0.tar.gz") == ["compiled/src/fast.cc"]


def test_lock_check_covers_the_supported_pythons_and_platforms():
    assert check_lock.SUPPORTED_PYTHONS == ("3.11", "3.12", "3.13")
    assert set(check_lock.PLATFORMS) == {"linux_x86_64", "linux_aarch64", "macos_arm64"}
    makefile = (REPO / "Makefile").read_text()
    assert "SUPPORTED_PYTHONS := 3.11 3.12 3.13" in makefile
