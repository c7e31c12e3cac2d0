"""The self-contained HTML report of a run: what was run, methods, results, claims, provenance.

    python -m lsq.report.html --config results/run/config.yaml \
        --lock environment.lock --template paper/report.html.j2 --results results \
        --output paper/build/report.html

Figures are embedded (base64 PNG and GIF), so the file opens from disk in any browser.
Every number comes from the files under ``--results``; every verdict from
:mod:`lsq.analysis.claims`, its headline and decisive effects from
:mod:`lsq.analysis.summary`.  The page opens on the verdicts (a summary and a forest
plot of the decisive effects), then one section per claim with its deciding figure;
every figure's caption is the one ``snakemake --report`` shows
(``workflow/report/figures.rst``).  A figure that an experiment must have and that is
missing stops the report with its name (exit status 1).
"""

from __future__ import annotations

import argparse
import base64
import datetime as dt
import hashlib
import html
import io as bytes_io
import platform
import re
import struct
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import jinja2
import pandas as pd
import yaml
from markupsafe import Markup

from lsq import __version__, io, precision, registry
from lsq.analysis import claims, summary
from lsq.analysis.stats import read_stats
from lsq.run.plan import Plan
from lsq.run.tuning import read_selection
from lsq.swing.config import GiantSwingTaskConfig

CAPTIONS = Path(__file__).resolve().parents[2] / "workflow" / "report" / "figures.rst"
CSS_PX_PER_INCH = 96
LONG_TABLE = 8  # evidence tables longer than this many rows start collapsed


def levelled() -> tuple[str, ...]:
    """Return the analyses whose report section gives the levelling of the conditions
    (claims.levelling; ``lsq.registry``; also the module attribute ``LEVELLED``)."""
    return tuple(name for name, spec in registry.analyses().items() if spec.levelled)


def __getattr__(name: str):
    if name == "LEVELLED":
        return levelled()
    if name == "DECIDING":  # judge -> (analysis, figure) of its deciding figures, in order
        return registry.deciding()
    raise AttributeError(f"module 'lsq.report.html' has no attribute {name!r}")


class MissingFigure(Exception):
    """A figure the report must show is not on disk."""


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


def image_size(data: bytes) -> tuple[int, int]:
    """Return (width, height) in pixels of PNG or GIF ``data``, from its header."""
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return struct.unpack(">II", data[16:24])
    if data[:6] in (b"GIF87a", b"GIF89a"):
        return struct.unpack("<HH", data[6:10])
    raise ValueError("not a PNG or GIF")


def embed_png(
    path: Path, mime: str = "image/png", *, alt: str | None = None, dpi: float | None = None
) -> Markup:
    """Return an <img> tag with the image at ``path`` embedded (PNG unless ``mime`` says).

    ``dpi``: the resolution it was drawn at, so it is shown at its size in inches (and its
    fonts at their point size); without it, at its size in pixels.  Width and height are
    set, so the page does not reflow as images decode.
    """
    raw = path.read_bytes()
    width, height = image_size(raw)
    if dpi:
        width, height = (round(x * CSS_PX_PER_INCH / dpi) for x in (width, height))
    data = base64.b64encode(raw).decode("ascii")
    alt = html.escape(alt if alt is not None else path.stem, quote=True)
    return Markup(
        f'<img alt="{alt}" width="{width}" height="{height}" src="data:{mime};base64,{data}">'
    )


def caption(experiment: str, name: str, template: Path = CAPTIONS) -> str:
    """Return the figure's caption as plain text, rendered from the same template that
    ``snakemake --report`` renders (``workflow/report/figures.rst``)."""
    wildcards = SimpleNamespace(name=name, experiment=experiment)
    text = jinja2.Template(template.read_text()).render(
        snakemake=SimpleNamespace(wildcards=wildcards)
    )
    return " ".join(text.split())


def caption_html(text: str) -> Markup:
    """Return a caption with its reStructuredText literals (``x``) as <code>."""
    escaped = html.escape(text)
    return Markup(re.sub(r"``(.+?)``", r"<code>\1</code>", escaped))


def alt_text(experiment: str, name: str, text: str) -> str:
    """Return an image's alt text: what it shows (the caption's first sentence)."""
    plain = text.replace("``", "")
    return f"{experiment}, {name}: {summary.first_sentence(plain)}"


def figure_entry(directory: Path, experiment: str, name: str, dpi: float | None) -> dict:
    """Return the template's view of one figure file (``name`` with its suffix)."""
    path = directory / name
    if not path.is_file():
        raise MissingFigure(f"figure {name} of experiment {experiment} is missing: {path}")
    stem = path.stem
    text = caption(experiment, stem)
    mime = "image/gif" if path.suffix == ".gif" else "image/png"
    return {
        "name": stem,
        "file": f"results/figures/{experiment}/{name}",
        "img": embed_png(path, mime, alt=alt_text(experiment, stem, text), dpi=dpi),
        "caption": caption_html(text),
        "main": caption_html(text.split(" Experiment ``", 1)[0]),
        "id": f"fig-{experiment}-{stem}",
    }


def figure_dpi(path: Path) -> float | None:
    """Return the resolution a PNG was saved at (its pHYs chunk), or None without one."""
    raw = path.read_bytes()
    at = raw.find(b"pHYs")
    if at < 0:
        return None
    per_metre, _, unit = struct.unpack(">IIB", raw[at + 4 : at + 13])
    return per_metre * 0.0254 if unit == 1 else None


def compact_tests(rows: pd.DataFrame, *, with_experiment: bool = False) -> Markup:
    """Return target-vs-other comparisons as a compact table: effect and CI rounded to the
    CI's precision, p and Holm p to two digits, the outcome."""
    if rows is None or rows.empty:
        return Markup("<p><em>none</em></p>")
    out = []
    for _, row in rows.iterrows():
        effect, low, high = precision.estimate(row["diff_mean"], row["ci_low"], row["ci_high"])
        out.append(
            {
                **({"experiment": row["experiment"]} if with_experiment else {}),
                "problem": row["problem"],
                "metric": row["metric"],
                "comparison": f"{row['target']} − {row['other']}",
                "effect": effect,
                "95% CI": f"[{low}, {high}]",
                "p": precision.p_value(row.get("p_value", float("nan"))),
                "Holm p": precision.p_value(row["p_holm"]),
                "n": int(row["n"]) if "n" in row and pd.notna(row["n"]) else "—",
                "outcome": row["outcome"],
            }
        )
    frame = pd.DataFrame(out)
    if frame["problem"].nunique() == 1 and not with_experiment:
        frame = frame.drop(columns="problem")
    return html_table(frame)


def compact_final(final: pd.DataFrame) -> Markup:
    """Return final.csv as one row per (problem, condition), one column per summary:
    "mean [low, high]" rounded to the CI's precision."""
    if final is None or final.empty:
        return Markup("<p><em>none</em></p>")
    cells = final.assign(
        value=[
            precision.with_ci(r.mean, r.ci_low, r.ci_high) for r in final.itertuples(index=False)
        ]
    )
    wide = cells.pivot_table(
        index=["problem", "condition"],
        columns="metric",
        values="value",
        aggfunc="first",
        sort=False,
    ).reset_index()
    wide.columns.name = None
    if wide["problem"].nunique() == 1:
        wide = wide.drop(columns="problem")
    return html_table(wide)


# The estimate columns of the judges' tables, each beside its ci_low and ci_high.
ESTIMATES = ("diff_mean", "mean", "gain")


def rounded_to_ci(frame: pd.DataFrame) -> pd.DataFrame:
    """Return ``frame`` with its estimate and CI columns (``ESTIMATES``, ci_low, ci_high)
    as text rounded to each row's CI (lsq.precision); "—" where a row has none."""
    estimate = next((c for c in ESTIMATES if c in frame), None)
    if estimate is None or not {"ci_low", "ci_high"} <= set(frame.columns):
        return frame
    cells = [
        precision.estimate(*(float(x) for x in (m, lo, hi)))
        if all(pd.notna(x) for x in (m, lo, hi))
        else ("—", "—", "—")
        for m, lo, hi in zip(frame[estimate], frame["ci_low"], frame["ci_high"], strict=True)
    ]
    out = frame.copy()
    for k, column in enumerate((estimate, "ci_low", "ci_high")):
        out[column] = [c[k] for c in cells]
    return out


def plain_table(frame: pd.DataFrame) -> Markup:
    """Return a judge's own table: estimates and CIs to the CI's precision, its other
    numbers to three significant digits."""
    if frame is None or frame.empty:
        return Markup("<p><em>none</em></p>")
    return Markup(
        rounded_to_ci(frame).to_html(
            index=False, float_format="{:.3g}".format, classes="data", border=0, na_rep="—"
        )
    )


def forest_rows(effects: pd.DataFrame, families: list[dict]) -> pd.DataFrame:
    """Return the forest plot's rows (lsq.report.figures.forest_plots' columns) from the claims'
    decisive effects (with lsq.analysis.claims.standardised's columns, ``claim_id``, ``task`` and
    ``verdict``), grouped by family (``families``: the report's family views) and task."""
    rows = []
    for family in families:
        members = family["members"]
        head = members[0]
        title = f"{head['number']}. {head['title']}"
        if len(members) == 1 and head["task"]:
            title += f" · {head['task']}"
        for member in members:
            block = effects[effects["claim_id"] == member["id"]] if not effects.empty else effects
            task = f"{member['task']} (claim {member['number']})" if len(members) > 1 else ""
            for _, row in block.iterrows():
                sign = -1.0 if bool(row["lower_is_better"]) else 1.0
                low, high = sorted((sign * row["std_low"], sign * row["std_high"]))
                text = precision.with_ci(row["diff_mean"], row["ci_low"], row["ci_high"])
                text += {claims.POOLED_SD: " †", claims.NO_SD: " (no spread)"}.get(row["scale"], "")
                rows.append(
                    {
                        "family": title,
                        "task": task,
                        "label": summary.forest_label(row),
                        "effect": sign * row["std_diff"],
                        "ci_low": low,
                        "ci_high": high,
                        "text": text,
                        "scale": row["scale"],
                        "significant": row["outcome"] != "no significant difference",
                        "verdict": member["verdict"],
                    }
                )
    return pd.DataFrame(rows)


def embed_figure(fig, alt: str) -> Markup:
    """Return a matplotlib figure as an embedded PNG <img> at its printed size (closed)."""
    from lsq.report import figures

    buffer = bytes_io.BytesIO()
    fig.savefig(buffer, format="png", dpi=figures.DPI, bbox_inches="tight")
    figures.plt.close(fig)
    data = buffer.getvalue()
    width, height = (round(x * CSS_PX_PER_INCH / figures.DPI) for x in image_size(data))
    encoded = base64.b64encode(data).decode("ascii")
    return Markup(
        f'<img alt="{alt}" width="{width}" height="{height}" src="data:image/png;base64,{encoded}">'
    )


def forest(effects: pd.DataFrame, families: list[dict]) -> list[Markup]:
    """Return the forest plot of every claim's decisive effects, embedded: one image per
    printed page (lsq.report.figures.forest_plots); empty without an effect."""
    rows = forest_rows(effects, families)
    if rows.empty:
        return []
    from lsq.report import figures

    pages = figures.forest_plots(rows)
    images = []
    for page, fig in enumerate(pages, start=1):
        part = f", part {page} of {len(pages)}" if len(pages) > 1 else ""
        alt = (
            f"Forest plot{part}: each claim's decisive effects, standardised, with their "
            "95% confidence intervals, grouped by claim and task, oriented so that right of "
            "the vertical no-effect line favours the target; each row's raw effect beside it"
        )
        images.append(embed_figure(fig, alt))
    return images


SPECIFICATION_METRIC = "learning_reward"  # claim 2's: the curves shown side by side


def robustness_by_task(claim_specs: dict, evidence: dict) -> dict[str, pd.DataFrame]:
    """Return each task's robustness rows (task: the ``task`` of the first claim whose
    ``robustness`` names the study), in the claims' order."""
    out: dict[str, pd.DataFrame] = {}
    for claim in claim_specs.values():
        source = claim.get("robustness")
        found = evidence.get(source)
        if found is None or found.robustness.empty:
            continue
        task = claim.get("task") or source
        out.setdefault(task, found.robustness)
    return out


def specification_curves(robusts: dict[str, pd.DataFrame]) -> Markup | str:
    """Return the tasks' specification curves of claim 2's metric side by side, embedded,
    or "" without two tasks' studies."""
    from lsq.report import figures

    if len(robusts) < 2:
        return ""
    fig = figures.specification_curves(robusts, SPECIFICATION_METRIC)
    alt = (
        "Specification curves side by side, one panel per task: every LS-Q reading on every "
        "declared variant of the task, its learning reward minus the best tuned "
        "Q-learning's, with 95% confidence intervals, sorted by effect"
    )
    return embed_figure(fig, alt)


def drawn_problems(conditions: dict) -> set[str]:
    """Return the problems whose arm probabilities are drawn at random per run."""
    return {
        problem
        for problem, by_condition in conditions.items()
        if next(iter(by_condition.values()))["task"].get("prior", "fixed") != "fixed"
    }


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

    Criterion 4 (docs/giant_swing.md): the fraction of each condition's trials that made a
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
        **(
            dict(
                giant_swing_at_end=("giant_swing_at_end", "mean"),
                median_first_giant_swing_episode=("first_giant_swing_episode", "median"),
            )
            if "giant_swing_at_end" in per_trial
            else {}
        ),
    )
    numbers["learnable"] = html_table(learned.reset_index())
    return numbers


def experiment_figures(results: Path, name: str, analysis: str, conditions: list[str]) -> dict:
    """Return {stem: figure entry} of every figure of the experiment; raise MissingFigure
    naming the first one lsq.report.figures should have written and did not."""
    from lsq.report import figures

    directory = results / "figures" / name
    for expected in figures.expected_figures(analysis, conditions):
        if not (directory / expected).is_file():
            raise MissingFigure(
                f"figure {expected} of experiment {name} is missing: {directory / expected}"
            )
    out = {}
    for path in sorted(directory.glob("*.png")):
        out[path.stem] = figure_entry(directory, name, path.name, figure_dpi(path))
    for path in sorted(directory.glob("*.gif")):
        out[path.stem] = figure_entry(directory, name, path.name, None)
    return out


def tuning_view(results: Path, name: str) -> dict | None:
    """Return a tuning experiment's rule and table (every candidate, the choice), or None."""
    path = results / "tuning" / f"{name}.yaml"
    if not path.is_file():
        return None
    data = yaml.safe_load(path.read_text())
    rows = [
        {
            "agent": group,
            "candidate": c["condition"].split(".", 1)[1],
            "overrides": " ".join(c["overrides"]),
            "mean": mean,
            "95% CI": f"[{low}, {high}]",
            "n": c["n"],
            "selected": "✔" if c["condition"] == entry["selected"] else "",
        }
        for group, entry in data["groups"].items()
        for c in entry["candidates"]
        for mean, low, high in [precision.estimate(c["mean"], c["ci_low"], c["ci_high"])]
    ]
    rule = data["rule"]
    return {
        "rule": f"each agent's candidate with the {rule['better']} {rule['statistic']} of "
        f"{rule['metric']}; ties: {rule['ties']}",
        "table": html_table(pd.DataFrame(rows)),
    }


def shown_conditions(plan: Plan, name: str, results: Path) -> dict[str, list[str]]:
    """Return each condition's overrides as run: a tuned one's are its tuning's choice."""
    experiment = plan.experiments[name]
    shown = dict(experiment.conditions)
    selections: dict[str, dict[str, list[str]]] = {}  # each selection file read once
    for condition, (tuning, group) in experiment.tuned.items():
        if tuning not in selections:
            path = results / "tuning" / f"{tuning}.yaml"
            selections[tuning] = read_selection(path) if path.is_file() else {}
        chosen = selections[tuning].get(group, [])
        shown[condition] = [f"(tuned in {tuning}, {group}:)", *chosen]
    return shown


def robustness_view(verdict: claims.Verdict) -> dict:
    """Return the template's view of a verdict's specifications: the rule for "holds" and
    one row per specification (empty where the verdict has none)."""
    robust = verdict.robustness if isinstance(verdict.robustness, dict) else {}
    table = robust.get("table")
    return {
        "robustness_rule": robust.get("rule", ""),
        "robustness_table": plain_table(table) if table is not None else "",
        "robustness_rows": 0 if table is None else len(table),
    }


def build(args: argparse.Namespace) -> str:
    """Return the report's HTML."""
    results = Path(args.results)
    config = yaml.safe_load(Path(args.config).read_text())
    plan = Plan(config, getattr(args, "scale", None), validate=False)
    experiments, evidence, drawn, figures_of = [], {}, set(), {}
    for name, experiment in plan.experiments.items():
        stats = read_stats(results / "stats" / name)
        conditions = yaml.safe_load((results / "tables" / f"{name}.conditions.yaml").read_text())
        analysis = experiment.spec["analysis"]
        drawn |= drawn_problems(conditions) if analysis == "bandit" else set()
        evidence[name] = claims.Evidence(
            name,
            analysis,
            stats["tests"],
            stats["final"],
            stats["curves"],
            arms_of(conditions),
            trials=stats["trials"],
            robustness=stats.get("robustness", pd.DataFrame()),
        )
        figures = (
            {}
            if getattr(args, "without_figures", False)
            else experiment_figures(results, name, analysis, list(experiment.conditions))
        )
        figures_of[name] = (analysis, figures)
        motion = [
            {"condition": c, "gif": figures[f"motion_{c}"], "curve": figures.get(f"reward_{c}")}
            for c in experiment.conditions
            if f"motion_{c}" in figures
        ]
        shown_with_motion = {f"reward_{c['condition']}" for c in motion}
        experiments.append(
            {
                "name": name,
                "id": f"exp-{name}",
                "spec": experiment.spec,
                "size": {
                    "trials": experiment.n_trials,
                    "chunk": experiment.chunk_size,
                    "jobs": len(experiment.chunks()),
                },
                "problems": experiment.problems,
                "conditions": shown_conditions(plan, name, results),
                "tuning": tuning_view(results, name),
                "parameters": html_table(parameters_table(conditions)),
                "common": common_parameters(conditions),
                "figures": [
                    f
                    for stem, f in figures.items()
                    if not stem.startswith("motion_") and stem not in shown_with_motion
                ],
                "motion": motion,
                "learnable": claims.learnability(experiment.spec.get("learnable"), stats["final"]),
                "calibration": calibration_of(results, name, stats["trials"])
                if analysis == "swing"
                else None,
                "calibration_agent": experiment.spec.get("calibration_agent"),
                "calibration_tuning": plan.calibration_tuning(name),
                "final": compact_final(stats["final"]),
                "final_rows": len(stats["final"]),
                "levelling": claims.levelling(stats["final"]) if analysis in levelled() else "",
                "tests": compact_tests(stats["tests"]) if not stats["tests"].empty else "",
                "tests_rows": len(stats["tests"]),
            }
        )
    verdicts, decisive = [], []
    claim_specs = config.get("claims") or {}
    for number, (claim_id, claim) in enumerate(claim_specs.items(), start=1):
        verdict = claims.judge(claim, evidence)
        judged_on = claims.on_problem(claim, evidence)
        view = summary.summarise(claim, verdict, judged_on, drawn)
        decisive.append(
            claims.standardised(view.effects, judged_on).assign(
                claim_number=number, claim_id=claim_id, verdict=verdict.verdict
            )
        )
        deciding = [
            figures[stem]
            for analysis, stem in registry.deciding().get(claim.get("judge", "not_run"), ())
            for name in claim.get("experiments", [])
            if name in figures_of and figures_of[name][0] == analysis
            for figures in [figures_of[name][1]]
            if stem in figures
        ]
        verdicts.append(
            {
                "id": claim_id,
                "anchor": f"claim-{claim_id}",
                "number": number,
                "title": summary.claim_title(claim_id, claim),
                "task": claim.get("task", ""),
                "family": claim.get("family") or claim_id,
                "statement": claim["statement"],
                "short_statement": summary.short_statement(claim["statement"]),
                "verdict": verdict.verdict,
                "headline": view.headline,
                "short_headline": view.short,
                "robustness": summary.robustness_text(verdict),
                "short_robustness": summary.robustness_text(verdict, short=True),
                # every specification of the robustness study, with the rule for "holds"
                **robustness_view(verdict),
                "robustness_counts": verdict.robustness,
                "summary": verdict.summary,
                "learning": verdict.learning,  # gain over the random level (claims 2, 3)
                "rule": caption_html(verdict.rule),  # ``literals`` as <code>
                "rule_gist": caption_html(summary.rule_gist(verdict.rule)),
                "figures": deciding,
                "decisive": compact_tests(view.effects, with_experiment=True)
                if not view.effects.empty
                else "",
                "evidence": compact_tests(view.evidence, with_experiment=True)
                if not view.evidence.empty
                else "",
                "evidence_rows": len(view.evidence),
                "decisive_rows": len(view.effects),
                "details": plain_table(verdict.details),
            }
        )
    # A figure is embedded once: with the first claim it decides; later claims and the
    # Results section link to it.
    shown_in = {}
    for c in verdicts:
        c["figures"] = [{**f, "shown_in": shown_in.get(f["id"])} for f in c["figures"]]
        for f in c["figures"]:
            shown_in.setdefault(f["id"], c)
    for entry in experiments:
        entry["figures"] = [{**f, "shown_in": shown_in.get(f["id"])} for f in entry["figures"]]
    by_id = {c["id"]: c for c in verdicts}
    families = [
        {
            "head": by_id[head],
            "members": [by_id[m] for m in members],
            "tally": summary.family_tally([by_id[m]["verdict"] for m in members], short=True)
            if len(members) > 1
            else "",
            # "holds in k of n specifications over the tasks (...)", the fragile tasks
            "robustness": summary.family_robustness(
                [(by_id[m]["task"], by_id[m]["robustness_counts"]) for m in members]
            ),
            "short_robustness": summary.family_robustness(
                [(by_id[m]["task"], by_id[m]["robustness_counts"]) for m in members],
                short=True,
            ),
        }
        for head, members in claims.families(claim_specs).items()
    ]
    for family in families:
        family["head"]["family_robustness"] = family["robustness"]
        for member in family["members"][1:]:
            member["head"] = family["head"]
    effects = pd.concat(decisive, ignore_index=True) if decisive else pd.DataFrame()
    repo = Path(__file__).resolve().parents[2]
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
    from lsq.report.figures import FOREST_CAP_SD

    return template.render(
        experiments=experiments,
        claims=verdicts,
        families=families,
        forest=forest(effects, families),
        specification_curves=specification_curves(robustness_by_task(claim_specs, evidence)),
        forest_cap=f"{FOREST_CAP_SD:g}",
        long_table=LONG_TABLE,
        provenance=provenance,
        swing_default=GiantSwingTaskConfig(),  # the methods' "by default" values
    )


def main(argv: list[str] | None = None) -> None:
    """Command line: write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True)
    parser.add_argument("--scale", help="default: the config's 'scale' (the run's)")
    parser.add_argument("--lock", required=True)
    parser.add_argument("--template", required=True)
    parser.add_argument("--results", required=True)
    parser.add_argument("--output", required=True)
    parser.add_argument(
        "--without-figures",
        action="store_true",
        help="leave every figure out (for tests of the rest); otherwise a missing one is an error",
    )
    args = parser.parse_args(argv)
    try:
        page = build(args)
    except MissingFigure as error:
        sys.exit(f"report: {error}")
    io.write_text(args.output, page)
    print(f"report -> {args.output}")


if __name__ == "__main__":
    main()
