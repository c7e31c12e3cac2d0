"""Reliability of the pipeline: determinism, interruption, damaged files, divergence, provenance.

Every test runs a small copy of the real ``config/config.yaml`` (:func:`small_config`):
the ``bandit`` experiment with two problems and three conditions and the ``swing``
experiment with two conditions, at scale smoke, and the claims that read only those.
The runs stop at the statistics (``STATS_TARGETS``), which is what the checks compare;
the whole DAG, figures and report included, is test_pipeline.py's.  Runs that several
tests read are built once per session, also under pytest-xdist (:func:`shared_workdir`),
and never modified: a test that changes files works on a copy.

What "identical results" means here (:func:`assert_same_results`):

- ``results/tables/{experiment}.parquet``: equal cell by cell, with equal columns,
  dtypes and row order after sorting by every column (``assert_frame_equal``,
  ``check_exact=True``, so floats to the last bit);
- ``results/tables/{experiment}.conditions.yaml`` and every CSV under
  ``results/stats/{experiment}/``: byte for byte.

The Parquet files themselves turn out byte-identical too, across runs, cores and chunk
sizes (the merged table is sorted, and pyarrow writes no time stamps or host names).
:func:`test_parquet_files_are_byte_identical_across_runs` checks that, so a change that
makes them differ is noticed; the promise is the cell-by-cell one above.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from io import BytesIO
from pathlib import Path

import pandas as pd
import pytest
import yaml

from lsq import io
from lsq.run.plan import Plan
from tests.conftest import (
    REPO,
    keep_experiments,
    run_snakemake,
    snakemake_command,
    snakemake_env,
)

pytestmark = pytest.mark.slow

EXPERIMENTS = ("bandit", "swing")
SMOKE = ("--config", "scale=smoke")  # last: --config takes every argument after it
STATS_TARGETS = tuple(f"results/stats/{e}/tests.csv" for e in EXPERIMENTS)
# what the table and statistics jobs of an experiment write (workflow/rules/)
TABLE = "results/tables/{experiment}.parquet"
CONDITIONS = "results/tables/{experiment}.conditions.yaml"
STATS = ("curves.csv", "final.csv", "tests.csv", "trials.csv")
RUN_CONFIG = "results/run/config.yaml"  # the effective config, which the report hashes
REPORT = "paper/build/report.html"
TRIAL = "results/trials/{experiment}/{problem}/{condition}/{chunk}.parquet"
MOTION = ".motion.parquet"  # what a recording trial job writes beside its table
# Chunk sizes that split every condition: bandit's 24 trials as 16 + 8, swing's 4 as 2 + 2.
SMALL_CHUNKS = {"bandit": 16, "swing": 2}
# After an interruption (SIGINT or SIGKILL) Snakemake refuses to start while an output of
# a job it did not see finish exists (IncompleteFilesException), even though lsq writes
# every file atomically; --rerun-incomplete makes it recompute those jobs.  After SIGKILL
# it also leaves its lock, which `snakemake --unlock` removes (test_interrupted_runs_resume).
RESUME = ("--rerun-incomplete",)


def small_config(chunks: dict[str, int] | None = None, *, batch: int | None = None) -> dict:
    """Return config/config.yaml cut down to two experiments, optionally re-chunked and
    with another ``batch`` (problems per job) for the bandit experiment."""
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    bandit = config["experiments"]["bandit"]
    bandit["problems"] = {k: bandit["problems"][k] for k in ("p0.6-0.4", "p0.9-0.8")}
    keep = {"bandit": ("ls", "ucb1_tuned", "thompson"), "swing": ("q_egreedy", "ls_q")}
    keep_experiments(config, EXPERIMENTS, keep)
    for experiment, size in (chunks or {}).items():
        config["experiments"][experiment]["scales"]["smoke"]["chunk"] = size
    if batch is not None:
        bandit["batch"] = batch
    return config


def write_config(workdir: Path, config: dict) -> None:
    """Write ``config`` as ``workdir/config/config.yaml``."""
    (workdir / "config").mkdir(parents=True, exist_ok=True)
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))


def expected_chunks(config: dict) -> set[Path]:
    """Return the relative paths of every trial table the plan of ``config`` asks for."""
    plan = Plan(config, "smoke", validate=False)
    return {Path(p) for e in plan.experiments for p in plan.trial_files(e, TRIAL)}


def chunk_mtimes(workdir: Path) -> dict[Path, int]:
    """Return {relative path: mtime in ns} of the trial tables under their final names."""
    root = workdir / "results" / "trials"
    if not root.is_dir():
        return {}
    return {
        p.relative_to(workdir): p.stat().st_mtime_ns
        for p in root.rglob("chunk-*.parquet")
        if not p.name.endswith(MOTION)  # the recorded motion beside a giant-swing table
    }


def shared_workdir(tmp_path_factory, name: str, build) -> Path:
    """Return a workdir that ``build(workdir)`` filled, built once per test session.

    With pytest-xdist each worker has its own base temp dir under a common parent; the
    run is built there once, under a file lock, and the other workers wait and reuse it.
    """
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent
    workdir, done = base / f"reliability-{name}", base / f"reliability-{name}.done"
    with open(base / f"reliability-{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            shutil.rmtree(workdir, ignore_errors=True)
            workdir.mkdir()
            build(workdir)
            done.touch()
    return workdir


def fresh_run(*args: str, chunks: dict[str, int] | None = None, batch: int | None = None):
    """Return a builder: write the small config, run Snakemake with ``args`` at smoke scale."""

    def build(workdir: Path) -> None:
        write_config(workdir, small_config(chunks, batch=batch))
        run_snakemake(workdir, *args, *SMOKE)

    return build


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> Path:
    """The reference run: 2 cores, up to the statistics and the recorded config."""
    return shared_workdir(
        tmp_path_factory, "clean", fresh_run("--cores", "2", *STATS_TARGETS, RUN_CONFIG)
    )


@pytest.fixture(scope="module")
def repeat(tmp_path_factory) -> Path:
    """The same config again, on 2 cores, up to the statistics."""
    return shared_workdir(tmp_path_factory, "repeat", fresh_run("--cores", "2", *STATS_TARGETS))


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> Path:
    """The same config on 1 core, up to the statistics."""
    return shared_workdir(tmp_path_factory, "serial", fresh_run("--cores", "1", *STATS_TARGETS))


@pytest.fixture(scope="module")
def chunked(tmp_path_factory) -> Path:
    """The same trials split into several chunks per condition, and the bandit problems
    into one job each rather than one batch, up to the statistics."""
    return shared_workdir(
        tmp_path_factory,
        "chunked",
        fresh_run("--cores", "2", *STATS_TARGETS, chunks=SMALL_CHUNKS, batch=1),
    )


def read_sorted(path: Path) -> pd.DataFrame:
    """Return the table at ``path`` sorted by every column, with a fresh index."""
    table = pd.read_parquet(path)
    return table.sort_values(list(table.columns), kind="stable").reset_index(drop=True)


def assert_same_results(a: Path, b: Path) -> None:
    """Assert that two workdirs hold identical tables and statistics (module docstring)."""
    for experiment in EXPERIMENTS:
        table = TABLE.format(experiment=experiment)
        pd.testing.assert_frame_equal(
            read_sorted(a / table), read_sorted(b / table), check_exact=True, obj=table
        )
        conditions = CONDITIONS.format(experiment=experiment)
        assert (a / conditions).read_bytes() == (b / conditions).read_bytes(), conditions
        stats = sorted(p.name for p in (a / "results/stats" / experiment).glob("*.csv"))
        assert stats == list(STATS)
        for name in stats:
            path = f"results/stats/{experiment}/{name}"
            assert (a / path).read_bytes() == (b / path).read_bytes(), f"{path} differs"


# --- 1. determinism ---------------------------------------------------------------------


def test_two_runs_give_identical_results(clean, repeat):
    assert_same_results(clean, repeat)


def test_one_and_two_cores_give_identical_results(repeat, serial):
    assert_same_results(repeat, serial)


def test_chunk_size_and_batching_do_not_change_results(clean, chunked):
    # The reference simulates the bandit problems of a condition in one batch job.
    assert sorted(p.name for p in (clean / "results/trials/bandit").iterdir()) == ["batch-000"]
    # The chunked run really is split: a job per problem, several chunks per condition,
    # an uneven last one.
    bandit_ls = sorted((chunked / "results/trials/bandit/p0.6-0.4/ls").glob("*.parquet"))
    assert [p.name for p in bandit_ls] == ["chunk-000.parquet", "chunk-001.parquet"]
    assert pd.read_parquet(bandit_ls[-1])["trial"].unique().tolist() == list(range(16, 24))
    swing_ls_q = (chunked / "results/trials/swing/default/ls_q").glob("*.parquet")
    assert len([p for p in swing_ls_q if not p.name.endswith(MOTION)]) == 2
    assert_same_results(clean, chunked)


def test_parquet_files_are_byte_identical_across_runs(clean, repeat, serial, chunked):
    for experiment in EXPERIMENTS:
        path = TABLE.format(experiment=experiment)
        reference = (clean / path).read_bytes()
        for other in (repeat, serial, chunked):
            assert (other / path).read_bytes() == reference, f"{other.name}: {path}"


# --- 2. faults ----------------------------------------------------------------------------


def start(workdir: Path, *args: str) -> tuple[subprocess.Popen, Path]:
    """Start Snakemake on the stats targets in its own process group (a session).

    Return the process and the file its output goes to.
    """
    log = workdir / f"run-{time.monotonic_ns()}.log"
    with open(log, "w") as handle:
        process = subprocess.Popen(
            snakemake_command(workdir, "--cores", "2", *args, *STATS_TARGETS, *SMOKE),
            stdout=handle,
            stderr=subprocess.STDOUT,
            env=snakemake_env(),
            start_new_session=True,
            # pytest-xdist's workers ignore SIGINT, and a Python started with SIGINT ignored
            # keeps ignoring it: restore the default so Snakemake sees the Ctrl-C
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
    return process, log


def interrupt_when(
    process: subprocess.Popen, ready, sig: signal.Signals, timeout=120, settle=1.0
) -> None:
    """Send ``sig`` to ``process``'s whole group as soon as ``ready()``; wait for it to end."""
    deadline = time.monotonic() + timeout
    while not ready():
        assert process.poll() is None, "the run ended before it could be interrupted"
        assert time.monotonic() < deadline, "no trial chunk finished in time"
        time.sleep(0.02)
    time.sleep(settle)  # let Snakemake record the job that made ``ready`` true
    os.killpg(process.pid, sig)
    process.wait(timeout=60)
    # SIGKILL always shows in the status; after SIGINT Snakemake can exit 0 under load
    # (seen in make test): the callers check that the run stopped mid-way by its chunks,
    # which is what matters
    assert process.returncode != 0 or sig == signal.SIGINT


def assert_complete_tables(workdir: Path) -> None:
    """Assert that every trial table under its final name is whole: footer, columns, rows."""
    for path in chunk_mtimes(workdir):
        table = io.read_table(workdir / path, ["experiment", "problem", "condition", "trial"])
        assert table["trial"].nunique() >= 1


def incomplete_files(workdir: Path) -> tuple[set[Path], str]:
    """Return the files Snakemake calls incomplete (dry run without --rerun-incomplete)."""
    result = run_snakemake(workdir, "-n", "--cores", "2", *STATS_TARGETS, *SMOKE, check=False)
    output = result.stdout + result.stderr
    if result.returncode == 0:
        return set(), output
    assert "IncompleteFilesException" in output, output[-3000:]
    listed = output.split("Incomplete files:", 1)[1]
    return {Path(m) for m in re.findall(r"^(results/\S+)$", listed, re.M)}, output


def downstream_outputs() -> set[Path]:
    """Return the outputs of the table and statistics jobs up to ``STATS_TARGETS``."""
    return {
        Path(path)
        for e in EXPERIMENTS
        for path in (
            TABLE.format(experiment=e),
            CONDITIONS.format(experiment=e),
            *(f"results/stats/{e}/{name}" for name in STATS),
        )
    }


def test_interrupted_runs_resume(tmp_path, clean):
    """SIGINT, then SIGKILL of the whole group, then a rerun: complete, minimal, equal."""
    workdir = tmp_path / "faults"
    # a job per problem and per 6 bandit trials (26 jobs): enough to stop between, even when
    # the 12.5-ms giant swing's chunks finish fast on a loaded machine
    config = small_config({"bandit": 6}, batch=1)
    write_config(workdir, config)
    every = expected_chunks(config)

    # Ctrl-C (SIGINT to the group) once some but not all chunks are finished.
    # (Ready when a chunk is on disk under its final name: Snakemake's own "Finished" lines
    # reached the log too late under make test's load, after every job had run.)
    process, log = start(workdir)
    interrupt_when(process, lambda: len(chunk_mtimes(workdir)) >= 1, signal.SIGINT)
    after_interrupt = chunk_mtimes(workdir)
    assert 0 < len(after_interrupt) < len(every)
    assert_complete_tables(workdir)

    # Start again (the flag: see RESUME); SIGKILL snakemake and its jobs mid-run.
    process, log = start(workdir, *RESUME)
    done = len(after_interrupt)
    interrupt_when(process, lambda: len(chunk_mtimes(workdir)) > done, signal.SIGKILL)
    before = chunk_mtimes(workdir)
    assert len(before) < len(every), "the killed run did not stop mid-way"
    assert_complete_tables(workdir)

    # What a killed write leaves (a temporary name) must not be taken for a result.
    leftover = workdir / "results/trials/bandit/p0.6-0.4/ls/.chunk-000.parquet.killed.tmp"
    leftover.parent.mkdir(parents=True, exist_ok=True)
    leftover.write_bytes(b"PAR1 half a table")

    # Without --rerun-incomplete Snakemake lists the outputs of jobs it never saw finish:
    # trial jobs, and the table or statistics job of an experiment whose chunks had all
    # finished (the giant swing's, whose four chunks are fast, can be the one killed).
    incomplete, dry_output = incomplete_files(workdir)
    outputs = (".parquet", ".yaml", MOTION)
    planned = {p.with_suffix(s) for p in every for s in outputs} | downstream_outputs()
    assert incomplete <= planned, sorted(incomplete - planned)
    # SIGKILL left Snakemake's lock on the directory: a plain rerun would stop at it.
    assert any((workdir / ".snakemake/locks").iterdir())
    run_snakemake(workdir, "--unlock", *SMOKE)
    run_snakemake(workdir, "--cores", "2", *RESUME, *STATS_TARGETS, *SMOKE)

    after = chunk_mtimes(workdir)
    assert set(after) == every
    kept = {p for p in before if after[p] == before[p]}
    # Exactly the chunks Snakemake had recorded as finished are kept; the rest are redone.
    assert kept == set(before) - incomplete, dry_output[-3000:]
    assert kept
    assert leftover.exists()
    assert_same_results(workdir, clean)


def test_interrupted_write_leaves_no_file_under_the_final_name(tmp_path, monkeypatch):
    table = pd.DataFrame({"trial": [0, 1], "regret": [0.5, 1.5]})
    final = tmp_path / "chunk-000.parquet"
    io.write_table(final, table)
    old = final.read_bytes()
    written = {}

    def half_then_fail(self, path, *args, **kwargs):
        written["tmp"] = Path(path)
        Path(path).write_bytes(old[: len(old) // 2])
        raise KeyboardInterrupt  # as a Ctrl-C mid-write

    monkeypatch.setattr(pd.DataFrame, "to_parquet", half_then_fail)
    with pytest.raises(KeyboardInterrupt):
        io.write_table(final, table)
    assert written["tmp"].parent == final.parent and written["tmp"].name != final.name
    assert final.read_bytes() == old  # the complete earlier version, untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == [final.name]  # temp file removed

    fresh = tmp_path / "new" / "chunk-001.parquet"
    with pytest.raises(KeyboardInterrupt):
        io.write_table(fresh, table)
    assert list(fresh.parent.iterdir()) == []


def test_merge_reads_only_the_planned_chunks(tmp_path, repeat):
    """A temporary file beside the chunks (a killed write) does not reach the table."""
    chunks = sorted((repeat / "results/trials/bandit").rglob("chunk-*.parquet"))
    work = tmp_path / "trials"
    shutil.copytree(repeat / "results/trials/bandit", work)
    (work / "batch-000/ls/.chunk-000.parquet.abcd.tmp").write_bytes(b"garbage")
    run = subprocess.run(
        [sys.executable, "-m", "lsq.run.tables", "--output", str(tmp_path / "t.parquet"),
         "--conditions", str(tmp_path / "c.yaml"),
         *(str(work / p.relative_to(repeat / "results/trials/bandit")) for p in chunks)],
        capture_output=True, text=True, cwd=tmp_path,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    pd.testing.assert_frame_equal(
        read_sorted(tmp_path / "t.parquet"),
        read_sorted(repeat / "results/tables/bandit.parquet"),
        check_exact=True,
    )


# --- 3. damaged trial tables --------------------------------------------------------------


def test_truncated_trial_table_fails_the_table_rule_naming_it(tmp_path, repeat):
    workdir = tmp_path / "damaged"
    shutil.copytree(repeat, workdir, symlinks=True)
    chunk = workdir / "results/trials/bandit/batch-000/ucb1_tuned/chunk-000.parquet"
    stat = chunk.stat()
    data = chunk.read_bytes()
    chunk.write_bytes(data[: len(data) // 2])
    os.utime(chunk, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # as old as before
    (workdir / "results/tables/bandit.parquet").unlink()  # so the table rule runs again

    result = run_snakemake(
        workdir, "--cores", "1", "results/tables/bandit.parquet", *SMOKE, check=False
    )
    assert result.returncode != 0
    assert "Error in rule table" in result.stdout + result.stderr
    log = (workdir / "results/logs/tables/bandit.log").read_text()
    assert "results/trials/bandit/batch-000/ucb1_tuned/chunk-000.parquet" in log
    assert "corrupt or truncated results file" in log
    assert chunk.stat().st_size == len(data) // 2  # the trial was not silently rerun
    assert not (workdir / "results/tables/bandit.parquet").exists()


def without_labels(data: bytes) -> bytes:
    """Return a valid Parquet file that lacks the label columns."""
    buffer = BytesIO()
    pd.DataFrame({"regret": [0.5]}).to_parquet(buffer)
    return buffer.getvalue()


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda data: b"", "corrupt or truncated"),
        (lambda data: data[:-8], "corrupt or truncated"),  # footer gone
        (lambda data: b"PAR1" + bytes(len(data) - 8) + b"PAR1", "corrupt or truncated"),
        (without_labels, "lacks columns"),
    ],
    ids=["empty", "no-footer", "zeroed", "no-labels"],
)
def test_damaged_trial_table_is_an_error_naming_it(tmp_path, repeat, damage, message):
    from lsq.run import tables

    chunks = sorted((repeat / "results/trials/bandit").rglob("chunk-*.parquet"))
    work = tmp_path / "trials"
    shutil.copytree(repeat / "results/trials/bandit", work)
    copies = [work / p.relative_to(repeat / "results/trials/bandit") for p in chunks]
    copies[1].write_bytes(damage(copies[1].read_bytes()))
    with pytest.raises(io.ResultsFileError, match=message) as error:
        tables.merge([str(p) for p in copies])
    assert str(copies[1]) in str(error.value)


# --- 4. divergence ------------------------------------------------------------------------

# A stiff, strong servo without damping at the default 5 ms step: MuJoCo blows up within
# the first control step of the first episode.
DIVERGING = [
    "task=giant_swing",
    "agent=q_egreedy",
    "task.servo_kp=1000",
    "task.servo_torque_limit=100",
    "task.servo_kv=0",
    "task.timestep=0.005",
    "task.episodes=2",
    "task.episode_steps=50",
]


def test_diverging_simulation_stops_the_trial_naming_it(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    result = subprocess.run(
        [sys.executable, "-m", "lsq.run.trial", *DIVERGING, "experiment=blowup", "problem=stiff",
         "condition=kp1000", "seed=7", "trials.first=3", "trials.count=2", "progress=false",
         f"output={out / 'chunk-000.parquet'}"],
        capture_output=True, text=True, cwd=tmp_path, timeout=120,
    )  # fmt: skip
    output = result.stdout + result.stderr
    assert result.returncode == 3, output
    line = next(x for x in output.splitlines() if "diverged" in x)
    assert "experiment blowup, problem stiff, condition kp1000, seed 7" in line
    assert re.search(r"diverged in trial [34] at control step \d+ of episode 0", line), line
    assert re.search(r"spawn_key=\([34],\)", line), line
    assert list(out.iterdir()) == []  # no table, no config, no temporary file


# --- 5. provenance ------------------------------------------------------------------------


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def head_commit() -> str:
    """Return HEAD's commit of the repository, or 'unknown' outside git."""
    try:
        return subprocess.run(
            ["git", "-C", str(REPO), "rev-parse", "HEAD"], check=True, capture_output=True,
            text=True,
        ).stdout.strip()  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def build_report(workdir: Path) -> str:
    """Run the report rule's command (workflow/rules/report.smk) in ``workdir``; return it.

    The figures are not built here, to save time (test_pipeline.py runs the whole DAG),
    so the report is built without them (a missing figure is otherwise an error).
    """
    command = [
        sys.executable, "-m", "lsq.report.html", "--config", RUN_CONFIG, "--scale", "smoke",
        "--lock", str(REPO / "environment.lock"), "--template",
        str(REPO / "paper/report.html.j2"), "--results", "results", "--output", REPORT,
        "--without-figures",
    ]  # fmt: skip
    result = subprocess.run(command, cwd=workdir, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    return (workdir / REPORT).read_text()


def test_report_records_provenance(clean, tmp_path):
    from lsq.report.html import git_commit

    workdir = tmp_path / "report"
    shutil.copytree(clean, workdir, symlinks=True)
    html = build_report(workdir)
    assert head_commit() in html  # HEAD, or 'unknown' outside git
    assert sha256(REPO / "environment.lock") in html
    config_hash = sha256(workdir / RUN_CONFIG)
    assert config_hash in html
    assert "bandit=20130101" in html and "swing=20130201" in html  # base seeds, from config
    outside = tmp_path / "not-a-repo"
    outside.mkdir()
    if subprocess.run(["git", "-C", str(outside), "rev-parse"], capture_output=True).returncode:
        assert git_commit(outside) == "unknown"

    # Change the config: the recorded config, and so its hash, change; nothing is re-simulated.
    config = yaml.safe_load((workdir / "config/config.yaml").read_text())
    config["experiments"]["bandit"]["description"] += " Changed."
    write_config(workdir, config)
    trials = chunk_mtimes(workdir)
    run_snakemake(workdir, "--cores", "2", *STATS_TARGETS, RUN_CONFIG, *SMOKE)
    assert chunk_mtimes(workdir) == trials
    new_html = build_report(workdir)
    new_hash = sha256(workdir / RUN_CONFIG)
    assert new_hash != config_hash
    assert new_hash in new_html and config_hash not in new_html
    assert "Changed." in new_html
