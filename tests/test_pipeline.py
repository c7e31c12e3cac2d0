"""End to end: the smoke-scale DAG on a copy of the config with one condition added."""

from __future__ import annotations

import re

import pandas as pd
import pytest
import yaml

from tests.conftest import run_snakemake

pytestmark = pytest.mark.slow

ADDED = "eps_0.2"
STACKED = "acrobot_v1"
# docs/design.md's worked example of a new agent, added as that file says: one config line
ADDED_AGENT = "q_egreedy_decay"


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory, repo):
    """Run the smoke DAG once in a scratch directory, with ADDED in the bandit experiment."""
    workdir = tmp_path_factory.mktemp("smoke")
    config = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    config["experiments"]["bandit"]["conditions"][ADDED] = [
        "agent=epsilon_greedy",
        "agent.epsilon=0.2",
    ]
    config["experiments"][STACKED]["conditions"][ADDED_AGENT] = [f"agent={ADDED_AGENT}"]
    # the quick scale's layout on one experiment: its conditions in two stacked jobs
    config["experiments"][STACKED]["scales"]["smoke"]["stack"] = True
    (workdir / "config").mkdir()
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    run_snakemake(workdir, "--cores", "2", "--config", "scale=smoke")
    return workdir


def test_added_condition_is_simulated_on_every_problem(smoke_run):
    table = pd.read_parquet(smoke_run / "results/tables/bandit.parquet")
    problems = set(table["problem"])
    assert set(table.loc[table["condition"] == ADDED, "problem"]) == problems


def test_added_condition_is_in_the_statistics(smoke_run):
    final = pd.read_csv(smoke_run / "results/stats/bandit/final.csv")
    tests = pd.read_csv(smoke_run / "results/stats/bandit/tests.csv")
    assert ADDED in set(final["condition"])
    assert ADDED in set(tests["other"])
    assert tests["p_holm"].between(0, 1).all()


def test_added_condition_is_in_the_figures_and_report(smoke_run):
    figures = sorted((smoke_run / "results/figures/bandit").glob("*.png"))
    assert {f.stem for f in figures} >= {"regret", "accuracy", "final_regret"}
    assert all(f.with_suffix(".pdf").is_file() for f in figures)
    html = (smoke_run / "paper/build/report.html").read_text()
    assert ADDED in html
    assert "agent.epsilon=0.2" in html  # the resolved parameters, not only the name
    assert "data:image/png;base64," in html  # self-contained


def test_added_agent_is_simulated_tested_and_reported(smoke_run):
    """docs/design.md, "How to add an agent": the agent's config line is all a run needs."""
    table = pd.read_parquet(smoke_run / f"results/tables/{STACKED}.parquet")
    added = table[table["condition"] == ADDED_AGENT]
    assert len(added) and added["reward"].notna().all()
    final = pd.read_csv(smoke_run / f"results/stats/{STACKED}/final.csv")
    tests = pd.read_csv(smoke_run / f"results/stats/{STACKED}/tests.csv")
    assert ADDED_AGENT in set(final["condition"])
    assert ADDED_AGENT in set(tests["other"])  # compared with the experiment's target
    html = (smoke_run / "paper/build/report.html").read_text()
    assert f"agent={ADDED_AGENT}" in html  # in the conditions table, with its overrides


def test_criterion_5_is_judged_on_the_main_experiments_own_trials(smoke_run):
    """The calibration reads criterion 5 from the main experiment's trials of its
    calibration_agent (no re-simulation) and the report says whose they are."""
    import json

    numbers = json.loads((smoke_run / "results/calibration/swing.json").read_text())
    learned = numbers["criteria"]["learnable"]
    config = yaml.safe_load((smoke_run / "config" / "config.yaml").read_text())
    swing = config["experiments"]["swing"]
    assert (learned["experiment"], learned["condition"], learned["seed"]) == (
        "swing", swing["calibration_agent"], swing["seed"],
    )  # fmt: skip
    trials = pd.read_csv(smoke_run / "results/stats/swing/trials.csv")
    rows = trials[trials["condition"] == learned["condition"]]
    assert learned["trials"] == len(rows) == swing["scales"]["smoke"]["trials"]
    assert learned["giant_swing_at_end"] == rows["giant_swing_at_end"].mean()
    assert learned["median_first_giant_swing_episode"] == rows["first_giant_swing_episode"].median()
    assert learned["passed"] is False  # judged, and fails: fewer than 20 trials
    html = (smoke_run / "paper/build/report.html").read_text()
    seed = swing["seed"]
    condition = learned["condition"]
    assert f"<code>swing</code>'s condition <code>{condition}</code> on its seed {seed}," in html
    assert "passed = False" in html


def test_a_stacked_scale_runs_the_untuned_and_the_tuned_conditions_in_one_job_each(smoke_run):
    """stack: true at a scale: two jobs (the tuned one after the tuning's checkpoint), and
    the experiment's table holds every condition, each with its own trials."""
    trials = smoke_run / "results" / "trials" / STACKED / "default"
    assert sorted(p.name for p in trials.iterdir()) == ["stack-000", "stack-001"]
    config = yaml.safe_load((smoke_run / "config" / "config.yaml").read_text())
    conditions = config["experiments"][STACKED]["conditions"]
    table = pd.read_parquet(smoke_run / "results" / "tables" / f"{STACKED}.parquet")
    assert sorted(table.condition.unique()) == sorted(conditions)
    stacks = [pd.read_parquet(trials / s / "chunk-000.parquet") for s in ("stack-000", "stack-001")]
    assert [sorted(t.condition.unique()) for t in stacks] == [
        sorted(c for c, v in conditions.items() if not isinstance(v, dict)),
        sorted(c for c, v in conditions.items() if isinstance(v, dict)),
    ]
    size = config["experiments"][STACKED]["scales"]["smoke"]["trials"]
    assert (table.groupby("condition").trial.nunique() == size).all()


def test_the_suite_task_by_config_runs_through_the_smoke_dag(smoke_run):
    """task=dm_suite's worked example, experiment dm_pendulum (docs/dm_suite.md): its
    conditions simulated on the suite's pendulum, its analysis's figures drawn, its
    section in the report."""
    config = yaml.safe_load((smoke_run / "config" / "config.yaml").read_text())
    spec = config["experiments"]["dm_pendulum"]
    table = pd.read_parquet(smoke_run / "results/tables/dm_pendulum.parquet")
    assert sorted(table.condition.unique()) == sorted(spec["conditions"])
    assert (table.groupby("condition").trial.nunique() == spec["scales"]["smoke"]["trials"]).all()
    assert "steps" not in table and table["greedy_success"].notna().any()
    for figure in ("learning_curve", "first_success", "stagnant_loops"):
        assert (smoke_run / f"results/figures/dm_pendulum/{figure}.png").is_file()
    html = (smoke_run / "paper/build/report.html").read_text()
    assert 'id="exp-dm_pendulum"' in html and 'id="fig-dm_pendulum-learning_curve"' in html


def test_report_counts_every_tasks_specifications_by_cause(smoke_run):
    for study in ("swing_robustness", "acrobot_v1_robustness", "cartpole_robustness"):
        rows = pd.read_csv(smoke_run / f"results/stats/{study}/robustness.csv")
        assert rows["power"].between(0, 1).all() and (rows["tests"] == 9).all()
        assert rows["inconclusive_chance"].between(0, 1).all()
        assert rows["baseline_learns"].dtype == bool
    html = (smoke_run / "paper/build/report.html").read_text()
    assert 'id="specification-curves"' in html
    # claim 2's family line: every task's count, one sum
    line = re.search(
        r"holds in (\d+) of (\d+) specifications over the 3 tasks \(giant swing (\d+) of "
        r"(\d+), Acrobot-v1 (\d+) of (\d+), cartpole swing-up (\d+) of (\d+)\)",
        html,
    )
    assert line, "no family robustness line"
    holds, total, *per_task = (int(x) for x in line.groups())
    assert holds == sum(per_task[0::2]) and total == sum(per_task[1::2])


def test_resolved_config_is_saved_beside_every_trial_table(smoke_run):
    found = (smoke_run / "results/trials").rglob("*.parquet")
    tables = sorted(p for p in found if not p.name.endswith(".motion.parquet"))
    assert tables
    for table in tables:
        # one document per problem the job simulated (several for a batch job)
        configs = list(yaml.safe_load_all(table.with_suffix(".yaml").read_text()))
        assert {c["problem"] for c in configs} == set(pd.read_parquet(table)["problem"])
        for config in configs:
            assert config["output"].endswith(table.name)
            assert {"task", "agent", "seed", "trials"} <= set(config)


def test_report_judges_claim_one_from_the_data(smoke_run):
    html = (smoke_run / "paper/build/report.html").read_text()
    verdicts = ("replicates", "partly replicates", "does not replicate")
    assert any(f"v-{v.replace(' ', '-')}" in html for v in verdicts)


def test_report_judges_claim_4_on_each_of_its_three_tasks(smoke_run):
    """Claim 4's family: the giant swing, Acrobot-v1 and the cartpole, each from its own
    sweeps (analysis task_sensitivity on the standard tasks), one line over the three."""
    html = (smoke_run / "paper/build/report.html").read_text()
    family = html.split('<a href="#claim-ls_q_needs_no_tuning">4.</a>', 1)[1].split("</tbody>")[0]
    # a task whose sweeps' baseline does not learn is counted apart (not testable)
    tally = (
        r'<span class="tally">(Holds on \d of 3 tasks|Holds on \d of the [12] learnable tasks?'
        r".*not testable on [12]|Judged on none of its 3)"
    )
    assert re.search(tally, family)
    for claim_id, task in (
        ("ls_q_needs_no_tuning", "giant swing"),
        ("ls_q_needs_no_tuning_acrobot_v1", "Acrobot-v1"),
        ("ls_q_needs_no_tuning_cartpole", "cartpole swing-up"),
    ):
        assert f'<a href="#claim-{claim_id}">{task}</a>' in family
        assert f'id="claim-{claim_id}"' in html
    sweeps = ("acrobot_v1_sensitivity", "acrobot_v1_bins", "cartpole_sensitivity", "cartpole_bins")
    for sweep in sweeps:
        assert f"{sweep}: ls_q significantly worse than q_egreedy at" in html
        assert (smoke_run / f"results/figures/{sweep}/sensitivity_final_reward.png").is_file()


def test_report_records_provenance(smoke_run, repo):
    import hashlib

    html = (smoke_run / "paper/build/report.html").read_text()
    lock = hashlib.sha256((repo / "environment.lock").read_bytes()).hexdigest()
    assert lock in html
    assert "20130101" in html  # the bandit experiment's base seed, from the config


def test_rerun_does_nothing(smoke_run):
    result = run_snakemake(smoke_run, "--cores", "2", "--config", "scale=smoke", "-n")
    assert "Nothing to be done" in result.stdout + result.stderr


def test_snakemake_report_has_captions(smoke_run):
    import zipfile

    from lsq.report.html import caption

    run_snakemake(smoke_run, "--cores", "1", "--config", "scale=smoke", "--report", "report.zip")
    assert (smoke_run / "report.zip").stat().st_size > 10_000
    with zipfile.ZipFile(smoke_run / "report.zip") as archive:
        pages = " ".join(
            archive.read(n).decode("utf-8", "replace")
            for n in archive.namelist()
            if n.endswith(".html")
        )
    ours = (smoke_run / "paper/build/report.html").read_text()
    # One source of captions (workflow/report/figures.rst) for both reports.
    for experiment, name in (("bandit", "regret_log"), ("swing", "stagnant_loops")):
        words = re.split(r"[`'(]", caption(experiment, name))[0][:45]
        assert len(words) > 30
        assert words in pages, (name, words)
        assert words in ours, (name, words)


def test_report_in_a_real_browser(smoke_run, repo):
    """The smoke report in headless Chromium at 1400 and 420 px: no horizontal overflow,
    every image decoded, no console error, every claim's anchor, the verdicts on the first
    screen, no figure cut in print; screenshots for a person in results/report-check/."""
    from tests import report_browser

    report_browser.require()
    config = yaml.safe_load((smoke_run / "config/config.yaml").read_text())
    result = report_browser.check(
        smoke_run / "paper/build/report.html",
        report_browser.claim_anchors(config),
        repo / "results" / "report-check",
    )
    assert report_browser.problems(result) == []
    wide, narrow = result["widths"]["1400"], result["widths"]["420"]
    assert wide["summary_rows"] == len(config["claims"])
    assert wide["images"] == narrow["images"] > len(config["experiments"])
    assert (repo / "results/report-check/report-420.png").stat().st_size > 0


def test_report_names_a_missing_figure(smoke_run, repo, tmp_path):
    import shutil

    from lsq.report import html as report

    results = tmp_path / "results"
    shutil.copytree(
        smoke_run / "results", results, ignore=shutil.ignore_patterns("trials", "trajectories")
    )
    (results / "figures/swing/filmstrip.png").unlink()
    args = [
        f"--config={results}/run/config.yaml",
        f"--lock={repo}/environment.lock",
        f"--template={repo}/paper/report.html.j2",
        f"--results={results}",
        f"--output={tmp_path}/report.html",
    ]
    with pytest.raises(SystemExit) as raised:
        report.main(args)
    assert "filmstrip.png of experiment swing is missing" in str(raised.value.code)
    assert not (tmp_path / "report.html").exists()


def test_trajectories_are_picked_from_the_recorded_motion(smoke_run, capsys, tmp_path):
    from lsq.run import trajectories

    config = yaml.safe_load((smoke_run / "config/config.yaml").read_text())
    conditions = list(config["experiments"]["swing"]["conditions"])
    recorded = pd.read_parquet(smoke_run / "results/trajectories/swing.parquet")
    assert sorted(set(recorded["condition"])) == sorted(conditions)
    for _, rows in recorded.groupby("condition"):
        assert set(rows["role"]) == {"typical", "most_stagnant"}
    # only the main experiment's trial jobs record motion (its figures show it)
    motion = sorted((smoke_run / "results/trials").glob("*/*/*/*.motion.parquet"))
    assert motion and {f.parts[-4] for f in motion} == {"swing"}
    # a motion file that lacks a chosen trial is refused, naming it, and nothing is written
    first = pd.read_parquet(motion[0])
    per_trial = pd.read_csv(smoke_run / "results/stats/swing/trials.csv")
    chosen = trajectories.choose(per_trial[per_trial["problem"] == per_trial["problem"].iloc[0]])
    dropped = int(chosen.loc[chosen["condition"] == first["condition"].iloc[0], "trial"].iloc[0])
    partial = tmp_path / "partial.motion.parquet"
    first[first["trial"] != dropped].to_parquet(partial)
    args = [
        "--motion", str(partial), *map(str, motion[1:]),
        f"--table={smoke_run}/results/tables/swing.parquet",
        f"--conditions={smoke_run}/results/tables/swing.conditions.yaml",
        f"--trials={smoke_run}/results/stats/swing/trials.csv",
        f"--output={tmp_path}/unused.parquet",
    ]  # fmt: skip
    with pytest.raises(SystemExit) as raised:
        trajectories.main(args)
    assert raised.value.code == 2
    assert f"holds no trial {dropped} of condition" in capsys.readouterr().err
    assert not (tmp_path / "unused.parquet").exists()
