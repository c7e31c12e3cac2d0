"""The self-contained HTML report of a run: what was run, methods, results, claims, provenance.

    python -m lsq.report --config results/run/config.yaml --scale paper \
        --lock environment.lock --template paper/report.html.j2 --results results \
        --output paper/build/report.html

Figures are embedded (base64 PNG), so the file opens from disk in any browser.  Every
number comes from the files under ``--results``; every verdict from :mod:`lsq.claims`.
"""

from __future__ import annotations

import argparse
import base64
import datetime as dt
import hashlib
import platform
import subprocess
from pathlib import Path

import jinja2
import pandas as pd
import yaml
from markupsafe import Markup

from lsq import __version__, claims, io
from lsq.plan import Plan
from lsq.stats import read_stats

FLOAT_FORMAT = "{:.4g}".format


def sha256(path: str | Path) -> str:
    """Return the SHA-256 hex digest of the file at ``path``."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def git_commit(repo: Path) -> str:
    """Return HEAD's commit (with '+dirty' for uncommitted changes), or 'unknown'."""
    try:
        commit = subprocess.run(
            ["git", "-C", str(repo), "rev-parse", "HEAD"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
        dirty = subprocess.run(
            [
                "git",
                "-C",
                str(repo),
                "status",
                "--porcelain",
                "--",
                "lsq",
                "config",
                "workflow",
                "Snakefile",
                "paper",
            ],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + ("+dirty" if dirty else "")


def html_table(frame: pd.DataFrame, columns: list[str] | None = None) -> Markup:
    """Return ``frame`` as an HTML table (numbers to 4 significant digits)."""
    if frame is None or frame.empty:
        return Markup("<p><em>none</em></p>")
    if columns:
        frame = frame[[c for c in columns if c in frame.columns]]
    return Markup(
        frame.to_html(index=False, float_format=FLOAT_FORMAT, classes="data", border=0, na_rep="—")
    )


def embed_png(path: Path, mime: str = "image/png") -> Markup:
    """Return an <img> tag with the image at ``path`` embedded (PNG unless ``mime`` says)."""
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return Markup(f'<img alt="{path.stem}" src="data:{mime};base64,{data}">')


def rule_times(benchmarks: Path) -> pd.DataFrame:
    """Return per-rule job counts and run times from Snakemake's benchmark files."""
    rows = []
    for path in sorted(benchmarks.rglob("*.tsv")):
        rule = path.relative_to(benchmarks).parts[0]
        frame = pd.read_csv(path, sep="\t")
        rows.append(
            {
                "rule": rule,
                "seconds": float(frame["s"].iloc[0]),
                "max_rss_mb": pd.to_numeric(frame["max_rss"], errors="coerce").iloc[0],
            }
        )
    if not rows:
        return pd.DataFrame()
    frame = pd.DataFrame(rows)
    return (
        frame.groupby("rule")
        .agg(
            jobs=("seconds", "size"),
            total_s=("seconds", "sum"),
            max_job_s=("seconds", "max"),
            peak_rss_mb=("max_rss_mb", "max"),
        )
        .reset_index()
    )


def arms_of(conditions: dict) -> dict[str, int]:
    """Return {problem: number of arms} from an experiment's resolved configs (bandits)."""
    out = {}
    for problem, by_condition in conditions.items():
        task = next(iter(by_condition.values()))["task"]
        if task.get("name") == "bandit":
            out[problem] = len(task["probs"]) if task["prior"] == "fixed" else task["arms"]
    return out


def flat_parameters(cfg: dict) -> dict:
    """Return a resolved trial config's seed and task/agent parameters as dotted keys."""
    return {
        "seed": cfg["seed"],
        **{f"task.{k}": v for k, v in cfg["task"].items()},
        **{f"agent.{k}": v for k, v in cfg["agent"].items()},
    }


def parameters_table(conditions: dict) -> pd.DataFrame:
    """Return one row per (problem, condition) with the parameters that vary between them."""
    frame = pd.DataFrame(
        [
            {"problem": problem, "condition": condition, **flat_parameters(cfg)}
            for problem, by_condition in conditions.items()
            for condition, cfg in by_condition.items()
        ]
    )
    # Show a column only where it varies; constant columns go to the 'common' list.
    varying = [c for c in frame.columns if frame[c].astype(str).nunique() > 1]
    return frame[
        ["problem", "condition", *[c for c in varying if c not in ("problem", "condition")]]
    ]


def common_parameters(conditions: dict) -> dict[str, str]:
    """Return the parameters that are equal across every (problem, condition)."""
    frame = pd.DataFrame(
        [
            {k: str(v) for k, v in flat_parameters(cfg).items()}
            for by_condition in conditions.values()
            for cfg in by_condition.values()
        ]
    )
    return {c: frame[c].iloc[0] for c in frame.columns if frame[c].nunique() == 1}


def calibration_of(results: Path, name: str, per_trial: pd.DataFrame) -> dict | None:
    """Return the domain's calibration numbers (criteria 1-3) and criterion 4 from the data.

    Criterion 4 (GIANT_SWING.md): the fraction of each condition's trials that made a
    full rotation at all, and the mean fraction of final episodes with one.
    """
    path = results / "calibration" / f"{name}.json"
    if not path.is_file():
        return None
    import json

    numbers = json.loads(path.read_text())
    censored = per_trial["first_swing_episode"].max()
    learned = per_trial.groupby("condition", sort=False).agg(
        trials=("trial", "size"),
        swung_at_all=("first_swing_episode", lambda x: float((x < censored).mean())),
        median_first_swing_episode=("first_swing_episode", "median"),
        swinging_at_end=("swinging_at_end", "mean"),
    )
    numbers["learnable"] = html_table(learned.reset_index())
    return numbers


def build(args: argparse.Namespace) -> str:
    """Return the report's HTML."""
    results = Path(args.results)
    config = yaml.safe_load(Path(args.config).read_text())
    plan = Plan(config, args.scale, validate=False)
    experiments, evidence = [], {}
    for name, experiment in plan.experiments.items():
        stats = read_stats(results / "stats" / name)
        conditions = yaml.safe_load((results / "tables" / f"{name}.conditions.yaml").read_text())
        evidence[name] = claims.Evidence(
            name,
            experiment.spec["analysis"],
            stats["tests"],
            stats["final"],
            stats["curves"],
            arms_of(conditions),
        )
        figures = sorted((results / "figures" / name).glob("*.png"))
        animations = sorted((results / "figures" / name).glob("*.gif"))
        experiments.append(
            {
                "name": name,
                "spec": experiment.spec,
                "size": {
                    "trials": experiment.n_trials,
                    "chunk": experiment.chunk_size,
                    "jobs": len(experiment.chunks()),
                },
                "problems": experiment.problems,
                "conditions": experiment.conditions,
                "parameters": html_table(parameters_table(conditions)),
                "common": common_parameters(conditions),
                "figures": [{"name": f.stem, "img": embed_png(f)} for f in figures],
                "animations": [
                    {"name": f.stem, "img": embed_png(f, "image/gif")} for f in animations
                ],
                "calibration": calibration_of(results, name, stats["trials"])
                if experiment.spec["analysis"] == "swing"
                else None,
                "final": html_table(stats["final"]),
                "levelling": claims.levelling(stats["final"])
                if experiment.spec["analysis"] in ("swing", "swing_sensitivity")
                else "",
                "tests": html_table(
                    stats["tests"],
                    [
                        "problem",
                        "metric",
                        "target",
                        "other",
                        "diff_mean",
                        "ci_low",
                        "ci_high",
                        "p_value",
                        "p_holm",
                        "n",
                        "outcome",
                    ],
                ),
            }
        )
    verdicts = []
    for claim_id, claim in config.get("claims", {}).items():
        verdict = claims.judge(claim, evidence)
        verdicts.append(
            {
                "id": claim_id,
                "statement": claim["statement"],
                "verdict": verdict.verdict,
                "summary": verdict.summary,
                "rule": verdict.rule,
                "details": html_table(verdict.details),
            }
        )
    repo = Path(__file__).resolve().parent.parent
    provenance = {
        "commit": git_commit(repo),
        "lsq_version": __version__,
        "lock_sha256": sha256(args.lock),
        "config_sha256": sha256(args.config),
        "scale": plan.scale,
        "seeds": {n: e.spec.get("seed", 0) for n, e in plan.experiments.items()},
        "python": platform.python_version(),
        "platform": platform.platform(),
        "generated": dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "rule_times": html_table(rule_times(results / "benchmarks")),
        "config_yaml": Path(args.config).read_text(),
    }
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(Path(args.template).parent),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
    )
    template = env.get_template(Path(args.template).name)
    return template.render(experiments=experiments, claims=verdicts, provenance=provenance)


def main(argv: list[str] | None = None) -> None:
    """Command line: write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True)
    parser.add_argument("--scale", required=True)
    parser.add_argument("--lock", required=True)
    parser.add_argument("--template", required=True)
    parser.add_argument("--results", required=True)
    parser.add_argument("--output", required=True)
    args = parser.parse_args(argv)
    io.write_text(args.output, build(args))
    print(f"report -> {args.output}")


if __name__ == "__main__":
    main()
