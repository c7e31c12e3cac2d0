"""Figures of one experiment, from its results table and statistics (seaborn).

    python -m lsq.report.figures --analysis bandit --table results/tables/bandit.parquet \
        --stats results/stats/bandit --outdir results/figures/bandit

Every figure is written as PNG and PDF and is a function of the tidy tables only.

Style (issue 13): a condition has one colour in every figure (``--colours``, from
:mod:`lsq.report.palette`; the target and its baseline drawn strongest); figures are at most
``MAX_WIDTH_IN`` wide with no font under ``MIN_FONT_PT``, so that shown at their size in the
report, or printed on A4, their text is at least 80% of the body text's size.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from lsq import io, precision, registry  # noqa: E402
from lsq.analysis.stats import read_stats, typical_trials  # noqa: E402
from lsq.report import palette

MIN_FONT_PT = 10.0  # the report's body text is 12 pt (16 px); 80% of it is 9.6 pt
MAX_WIDTH_IN = 7.2  # the printed text width of A4 with the report's 12 mm margins
MAX_PRINT_HEIGHT_IN = 9.0  # of the 10.7-in printed A4 height, room left for a caption
DPI = 150
sns.set_theme(context="paper", style="whitegrid", palette="colorblind")
plt.rcParams.update(
    {
        "font.size": MIN_FONT_PT,
        "axes.titlesize": MIN_FONT_PT,
        "axes.labelsize": MIN_FONT_PT,
        "xtick.labelsize": MIN_FONT_PT,
        "ytick.labelsize": MIN_FONT_PT,
        "legend.fontsize": MIN_FONT_PT,
        "legend.title_fontsize": MIN_FONT_PT,
        "figure.titlesize": MIN_FONT_PT + 1,
    }
)
# {condition: colour} of the experiment being drawn (main() sets it from --colours).
COLOURS: dict[str, str] = {}


def colour(condition: str) -> str:
    """Return the condition's colour (lsq.report.palette's, or a fixed fallback for a stray
    name)."""
    if condition not in COLOURS:
        fallback = (palette.SECOND_BASELINE, *palette.OTHERS)
        free = [c for c in fallback if c not in COLOURS.values()]
        COLOURS[condition] = free[0] if free else fallback[len(COLOURS) % len(fallback)]
    return COLOURS[condition]


def ci_decimals(rows: pd.DataFrame) -> int:
    """Return the decimals that the rows' typical 95% CI supports (lsq.precision)."""
    half = ((rows["ci_high"] - rows["ci_low"]) / 2).to_numpy(dtype=float)
    half = half[np.isfinite(half) & (half > 0)]
    return precision.decimals(float(np.median(half))) if len(half) else 1


def band_alpha(condition: str) -> float:
    """Return the opacity of a condition's CI band: the strong ones' show, the others' recede."""
    return 0.22 if colour(condition) in palette.STRONG else 0.08


def ordered_legend(ax_or_grid_axes) -> dict:
    """Return {label: handle} of every line drawn, the target and baseline first."""
    handles = {}
    for ax in ax_or_grid_axes:
        for line in ax.get_lines():
            label = line.get_label()
            if label and not label.startswith("_"):
                handles.setdefault(label, line)
    strong = [k for k in handles if colour(k) in palette.STRONG]
    strong.sort(key=lambda k: palette.STRONG.index(colour(k)))
    return {k: handles[k] for k in strong + [k for k in handles if k not in strong]}


def line_style(condition: str) -> dict:
    """Return matplotlib line options: the target and its baseline thick and on top."""
    strong = colour(condition) in palette.STRONG
    return {"color": colour(condition), "lw": 2.2 if strong else 1.3, "zorder": 3 if strong else 2}


LABELS = {
    "regret": "cumulative regret",
    "accuracy": "accuracy (best-arm rate)",
    "step": "pulls",
    "episode": "episode",
    "reward": "total reward per episode",
    "steps": "steps per episode",
    "rotations": "full rotations per 1000 steps",
    "stagnant": "fraction of trials in a stagnant loop",
    "success": "fraction of trials with a success (the goal reached)",
    "q_change": "mean |ΔQ| per step",
}


def save(fig: plt.Figure, outdir: Path, name: str) -> list[Path]:
    """Write ``fig`` as ``name``.png and .pdf in ``outdir``; return the paths."""
    outdir.mkdir(parents=True, exist_ok=True)
    paths = []
    for suffix in ("png", "pdf"):
        path = outdir / f"{name}.{suffix}"
        with io.atomic_path(path) as tmp:
            if suffix == "png":
                write_small_png(fig, tmp)
            else:
                fig.savefig(tmp, format=suffix, dpi=DPI, bbox_inches="tight")
        paths.append(path)
    plt.close(fig)
    return paths


def write_small_png(fig: plt.Figure, path: Path) -> None:
    """Write ``fig`` as a PNG of at most 256 colours (a third of the bytes of matplotlib's
    full-colour one, the same to the eye for line art), keeping its resolution."""
    from io import BytesIO

    from PIL import Image

    buffer = BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, bbox_inches="tight")
    buffer.seek(0)
    with Image.open(buffer) as image:
        small = image.convert("RGB").quantize(colors=256, dither=Image.Dither.NONE)
        small.save(path, format="png", optimize=True, dpi=(DPI, DPI))


def curve_panels(
    curves: pd.DataFrame, metric: str, time: str, *, col_wrap: int = 2, log_time: bool = False
) -> plt.Figure:
    """Return mean curves with 95% CI bands of ``metric``, one panel per problem
    (``log_time``: the time axis logarithmic, as bandit papers draw regret)."""
    data = curves[curves["metric"] == metric]
    if log_time:
        data = data[data[time] > 0]
    wrap = min(col_wrap, data["problem"].nunique())
    width = (MAX_WIDTH_IN - 1.6) / wrap  # leave room for the legend on the right
    grid = sns.FacetGrid(
        data, col="problem", col_wrap=wrap, sharey=False, height=width / 1.35, aspect=1.35
    )

    def band(data: pd.DataFrame, **_: object) -> None:
        ax = plt.gca()
        for condition, group in data.groupby("condition", sort=False):
            ax.plot(group[time], group["mean"], label=condition, **line_style(condition))
            ax.fill_between(
                group[time],
                group["ci_low"],
                group["ci_high"],
                color=colour(condition),
                alpha=band_alpha(condition),
                lw=0,
            )
        if log_time:
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())

    grid.map_dataframe(band)
    label = LABELS.get(time, time) + (" (log scale)" if log_time else "")
    grid.set_axis_labels(label, LABELS.get(metric, metric))
    grid.set_titles("{col_name}")
    grid.add_legend(legend_data=ordered_legend(grid.axes.flat), title="condition")
    return grid.figure


def final_points(final: pd.DataFrame, metric: str) -> plt.Figure:
    """Return the final mean of ``metric`` with its 95% CI per condition, per problem."""
    data = final[final["metric"] == metric].copy()
    problems = list(dict.fromkeys(data["problem"]))
    wrap = min(3, len(problems))
    rows = -(-len(problems) // wrap)
    fig, axes = plt.subplots(
        rows, wrap, figsize=(MAX_WIDTH_IN, 2.9 * rows), squeeze=False, sharey=True
    )
    for ax in axes.flat[len(problems) :]:
        ax.set_axis_off()
    for ax, problem in zip(axes.flat, problems, strict=False):
        block = data[data["problem"] == problem]
        y = np.arange(len(block))
        for k, row in enumerate(block.itertuples()):
            ax.errorbar(
                row.mean,
                k,
                xerr=[[row.mean - row.ci_low], [row.ci_high - row.mean]],
                fmt="o",
                capsize=3,
                color=colour(row.condition),
            )
        ax.set_yticks(y, block["condition"])
        ax.set_title(problem)
        ax.set_xlabel(f"final {LABELS.get(metric, metric)}")
    fig.tight_layout()
    return fig


def grid_heatmap(table: pd.DataFrame, tests: pd.DataFrame) -> plt.Figure:
    """Return the heatmap of final regret, target minus baseline, over (p1, p2).

    Cells are the mean paired difference; a dot marks a Holm-significant difference.
    """
    probs = table.groupby("problem")[["p_best", "gap"]].first()
    probs["p1"] = probs["p_best"].round(2)
    probs["p2"] = (probs["p_best"] - probs["gap"]).round(2)
    panels = list(dict.fromkeys(tests["other"]))
    panels.sort(key=lambda other: colour(other) not in palette.STRONG)  # the baseline first
    fig, axes = plt.subplots(
        len(panels), 1, figsize=(MAX_WIDTH_IN * 0.8, 5.0 * len(panels)), squeeze=False
    )
    for ax, other in zip(axes[:, 0], panels, strict=True):
        block = tests[tests["other"] == other].join(probs, on="problem")
        diff = block.pivot(index="p2", columns="p1", values="diff_mean").sort_index(ascending=False)
        limit = np.nanmax(np.abs(diff.to_numpy())) or 1.0
        sns.heatmap(
            diff,
            ax=ax,
            cmap="RdBu_r",
            center=0,
            vmin=-limit,
            vmax=limit,
            annot=True,
            fmt=f".{ci_decimals(block)}f",
            annot_kws={"size": MIN_FONT_PT},
            cbar_kws={"label": f"final regret: {block['target'].iloc[0]} - {other}"},
        )
        significant = block[block["p_holm"] < 0.05]
        for _, row in significant.iterrows():
            i = list(diff.index).index(row["p2"])
            j = list(diff.columns).index(row["p1"])
            ax.plot(j + 0.5, i + 0.82, marker="o", ms=3, color="black")
        ax.set_title(
            f"{block['target'].iloc[0]} minus {other} (dot: Holm p < 0.05)\n"
            "blue: target lower regret, red: higher"
        )
        ax.set_xlabel("p1 (better arm)")
        ax.set_ylabel("p2 (worse arm)")
    fig.tight_layout()
    return fig


def bandit_figures(
    table: pd.DataFrame, stats: dict[str, pd.DataFrame], outdir: Path, extra: dict
) -> None:
    """Write the regret and accuracy curves and the final-regret points."""
    save(curve_panels(stats["curves"], "regret", "step"), outdir, "regret")
    save(curve_panels(stats["curves"], "regret", "step", log_time=True), outdir, "regret_log")
    save(curve_panels(stats["curves"], "accuracy", "step"), outdir, "accuracy")
    save(final_points(stats["final"], "regret"), outdir, "final_regret")


def bandit_grid_figures(
    table: pd.DataFrame, stats: dict[str, pd.DataFrame], outdir: Path, extra: dict
) -> None:
    """Write the win/lose heatmap of the target against each baseline."""
    save(grid_heatmap(table, stats["tests"]), outdir, "grid_heatmap")


def learning_curves(
    table: pd.DataFrame, stats: dict[str, pd.DataFrame], metric: str = "reward"
) -> plt.Figure:
    """Return the paper's Fig. 4: ``metric`` per episode (the reward per 1000 steps; the
    steps per episode on Acrobot-v1), a typical trial and the mean."""
    typical = typical_trials(stats["trials"])
    curves = stats["curves"][stats["curves"]["metric"] == metric]
    conditions = list(dict.fromkeys(curves["condition"]))
    fig, (left, right) = plt.subplots(1, 2, figsize=(MAX_WIDTH_IN, 3.4), sharey=True)
    for condition in conditions:
        rows = table[(table["condition"] == condition) & (table["trial"] == typical[condition])]
        left.plot(
            rows["episode"],
            rows[metric],
            label=f"{condition} (trial {typical[condition]})",
            **line_style(condition),
        )
        mean = curves[curves["condition"] == condition]
        right.plot(mean["episode"], mean["mean"], label=condition, **line_style(condition))
        right.fill_between(
            mean["episode"],
            mean["ci_low"],
            mean["ci_high"],
            color=colour(condition),
            alpha=0.2,
            lw=0,
        )
    n = int(curves["n"].max())
    left.set_title("a typical trial (median final reward)")
    right.set_title(f"mean of {n} trials, 95% CI")
    for ax in (left, right):
        ax.set_xlabel(LABELS["episode"])
        ax.legend(fontsize=MIN_FONT_PT)
    left.set_ylabel(LABELS.get(metric, metric))
    fig.tight_layout()
    return fig


def first_swing_ecdf(
    stats: dict[str, pd.DataFrame],
    metric: str = "first_swing_episode",
    label: str = "episode of the first giant swing",
) -> plt.Figure:
    """Return the ECDF across trials of the episode of the first giant swing (or of
    another censored first-episode summary ``metric``, e.g. the acrobot's first success).

    Trials that never swing are censored beyond the last episode, so each curve ends at
    the fraction of trials that swung at all.
    """
    per_trial = stats["trials"]
    horizon = per_trial[metric].max()
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for condition, group in per_trial.groupby("condition", sort=False):
        episodes = np.sort(group[metric].to_numpy())
        swung = episodes[episodes < horizon] if (episodes == horizon).any() else episodes
        y = np.arange(1, len(swung) + 1) / len(episodes)
        ax.step(
            np.r_[0, swung], np.r_[0, y], where="post", label=condition, **line_style(condition)
        )
    ax.set_xlabel(label)
    ax.set_ylabel("fraction of trials")
    ax.set_ylim(0, 1.02)
    ax.legend(fontsize=MIN_FONT_PT)
    fig.tight_layout()
    return fig


def condition_curves(curves: pd.DataFrame, metric: str, *, log: bool = False) -> plt.Figure:
    """Return mean curves of ``metric`` with 95% CI bands, every condition in one panel."""
    fig = curve_panels(curves[curves["problem"] == curves["problem"].iloc[0]], metric, "episode")
    if log:
        for ax in fig.axes:
            ax.set_yscale("log")
    return fig


def stagnant_figure(curves: pd.DataFrame) -> plt.Figure:
    """Return the fraction of trials in a stagnant loop over learning time (lines: the
    learning episodes; points with 95% CIs: the greedy evaluation episodes, if any)."""
    fig = condition_curves(curves, "stagnant")
    problem = curves["problem"].iloc[0]
    greedy = curves[(curves["metric"] == "greedy_stagnant") & (curves["problem"] == problem)]
    if greedy.empty:
        return fig
    ax = fig.axes[0]
    groups = list(greedy.groupby("condition", sort=False))
    dodge = 0.012 * max(1, curves["episode"].max())  # side by side, not on top of each other
    for i, (condition, group) in enumerate(groups):
        ax.errorbar(
            group["episode"] + (i - (len(groups) - 1) / 2) * dodge,
            group["mean"],
            yerr=[group["mean"] - group["ci_low"], group["ci_high"] - group["mean"]],
            fmt="D",
            ms=5,
            capsize=3,
            color=colour(condition),
            markeredgecolor="black",
        )
    ax.set_title(f"{problem}\nlines: learning episodes;\ndiamonds: greedy evaluation")
    return fig


def giant_swing_figure(stats: dict[str, pd.DataFrame]) -> plt.Figure:
    """Return the sustained giant swing over learning: left, the fraction of trials whose
    episode is a giant-swing episode (lsq.metrics' flag), mean with 95% CI band;
    right, the ECDF across trials of the first giant-swing episode (censored trials
    beyond the last episode, so each curve ends at the fraction that ever got there)."""
    curves, per_trial = stats["curves"], stats["trials"]
    problem = curves["problem"].iloc[0]
    data = curves[(curves["metric"] == "giant_swing") & (curves["problem"] == problem)]
    fig, (left, right) = plt.subplots(1, 2, figsize=(MAX_WIDTH_IN, 3.4))
    colors = {c: colour(c) for c in dict.fromkeys(per_trial["condition"])}
    for condition, group in data.groupby("condition", sort=False):
        color = colors.get(condition)
        left.plot(group["episode"], group["mean"], label=condition, color=color)
        left.fill_between(
            group["episode"], group["ci_low"], group["ci_high"], alpha=0.2, color=color
        )
    left.set_xlabel(LABELS["episode"])
    left.set_ylabel("fraction of trials in a giant swing")
    left.set_ylim(-0.02, 1.02)
    left.set_title(f"{problem}: sustained rotation\nover each episode's last quarter")
    if "first_giant_swing_episode" in per_trial:
        horizon = per_trial["first_giant_swing_episode"].max()
        for condition, group in per_trial.groupby("condition", sort=False):
            episodes = np.sort(group["first_giant_swing_episode"].dropna().to_numpy())
            if len(episodes) == 0:
                continue
            reached = episodes[episodes < horizon] if (episodes == horizon).any() else episodes
            y = np.arange(1, len(reached) + 1) / len(episodes)
            right.step(np.r_[0, reached], np.r_[0, y], where="post", color=colors.get(condition))
    right.set_xlabel("episode of the first giant-swing episode")
    right.set_ylabel("fraction of trials")
    right.set_ylim(0, 1.02)
    left.legend(fontsize=MIN_FONT_PT)
    fig.tight_layout()
    return fig


STRIP_FRAMES = 8
GIF_SECONDS = 10.0
GIF_FRAMES = 50


def typical_reward_figure(
    table: pd.DataFrame, stats: dict[str, pd.DataFrame], condition: str
) -> plt.Figure:
    """Return one condition's reward per episode: its typical trial (the one its motion
    shows) over the mean of all its trials with the 95% CI band."""
    typical = typical_trials(stats["trials"])[condition]
    curves = stats["curves"]
    mean = curves[(curves["metric"] == "reward") & (curves["condition"] == condition)]
    rows = table[(table["condition"] == condition) & (table["trial"] == typical)]
    fig, ax = plt.subplots(figsize=(3.0, 2.3))  # beside a 240-px animation, two to a row
    ax.fill_between(
        mean["episode"], mean["ci_low"], mean["ci_high"], color=colour(condition), alpha=0.2, lw=0
    )
    ax.plot(mean["episode"], mean["mean"], color=colour(condition), lw=1, ls="--", label="mean")
    ax.plot(
        rows["episode"], rows["reward"], color=colour(condition), lw=2, label=f"trial {typical}"
    )
    ax.set_xlabel(LABELS["episode"])
    ax.set_ylabel("reward / 1000 steps")
    ax.set_title(condition)
    ax.legend(fontsize=MIN_FONT_PT)
    fig.tight_layout()
    return fig


def motion_figures(trajectories: pd.DataFrame, conditions: dict, outdir: Path) -> None:
    """Write film strips and GIFs of each condition's typical trial, and phase portraits.

    The film strip shows 3 s of the last episode, from its middle; the phase portraits
    contrast every condition's most stagnant trial with its typical one.
    """
    from lsq.swing.config import GiantSwingTaskConfig
    from lsq.swing.render import content_box, phase_portrait, render_frames, write_gif

    qpos = [c for c in trajectories.columns if c.startswith("qpos_")]
    typical = trajectories[trajectories["role"] == "typical"]
    names = list(dict.fromkeys(typical["condition"]))
    strips, movies = [], {}
    for condition in names:
        rows = typical[typical["condition"] == condition].sort_values("step")
        cfg = GiantSwingTaskConfig(**conditions[rows["problem"].iloc[0]][condition]["task"])
        middle = len(rows) // 2
        window = rows.iloc[middle : middle + int(round(3.0 / cfg.control_period)) + 1]
        frames = render_frames(cfg, window[qpos].to_numpy(), STRIP_FRAMES, size=(240, 240))
        strips.append((condition, int(rows["trial"].iloc[0]), frames))
        # 10 s of the last episode, every second control step (5 fps at a 0.1 s period)
        span = int(round(GIF_SECONDS / cfg.control_period))
        movie = rows.iloc[middle : middle + span][qpos].to_numpy()
        movies[condition] = render_frames(cfg, movie, GIF_FRAMES, size=(240, 240))
    # The animations too share one crop, so they show every condition at the same scale.
    movie_box = content_box([frame for frames in movies.values() for frame in frames])
    for condition, frames in movies.items():
        write_gif(
            [frame[movie_box] for frame in frames],
            outdir / f"motion_{condition}.gif",
            fps=max(1, round(GIF_FRAMES / GIF_SECONDS)),
        )
    # Cropped to what any strip's frames show, one crop for all: the robot fills the
    # frames and every condition is drawn at the same scale.
    box = content_box([frame for _, _, frames in strips for frame in frames])
    images = [np.concatenate([f[box] for f in frames], axis=1) for _, _, frames in strips]
    aspect = images[0].shape[0] / images[0].shape[1]
    # One strip a row; two a row from five conditions on, so that the figure fits a
    # printed A4 page whatever the robot's reach (a rotating robot's box is square).
    columns = 1 if len(strips) <= 4 else 2
    rows_n = -(-len(strips) // columns)
    strip_width = MAX_WIDTH_IN / columns
    fig, axes = plt.subplots(
        rows_n,
        columns,
        figsize=(MAX_WIDTH_IN, (strip_width * aspect + 0.45) * rows_n),
        squeeze=False,
    )
    for ax in axes.ravel()[len(strips) :]:
        ax.axis("off")
    for ax, (condition, trial, frames), image in zip(
        axes.ravel()[: len(strips)], strips, images, strict=True
    ):
        ax.imshow(image)
        width = image.shape[1] / len(frames)
        for k in range(1, len(frames)):
            ax.axvline(k * width, color="white", lw=2)
        ax.set_xticks([])
        ax.set_yticks([])
        for spine in ax.spines.values():
            spine.set_edgecolor(colour(condition))
            spine.set_linewidth(2)
        ax.set_title(
            f"{condition}, trial {trial}: 3 s of the last episode"
            + (", left to right" if columns == 1 else "")
        )
    fig.tight_layout()
    save(fig, outdir, "filmstrip")
    # Two panels a row, three from five conditions on, so that it fits a printed page.
    wrap = min(2 if len(names) <= 4 else 3, len(names))
    rows_n = -(-len(names) // wrap)
    fig, axes = plt.subplots(
        rows_n,
        wrap,
        figsize=(MAX_WIDTH_IN, min(3.0, 8.5 / rows_n) * rows_n),
        squeeze=False,
        sharey=True,
    )
    for ax in axes.flat[len(names) :]:
        ax.set_axis_off()
    for ax, condition in zip(axes.flat, names, strict=False):
        for role, color in (("most_stagnant", "#7F7F7F"), ("typical", colour(condition))):
            rows = trajectories[
                (trajectories["condition"] == condition) & (trajectories["role"] == role)
            ].sort_values("step")
            phase_portrait(
                ax,
                rows["bar_angle"],
                rows["bar_velocity"],
                color=color,
                label=f"{role.replace('_', ' ')} (trial {rows['trial'].iloc[0]})",
            )
        ax.set_title(condition)
        ax.legend(fontsize=MIN_FONT_PT, loc="upper left")
    fig.tight_layout()
    save(fig, outdir, "phase_portrait")


def swing_figures(
    table: pd.DataFrame, stats: dict[str, pd.DataFrame], outdir: Path, extra: dict
) -> None:
    """Write the learning curves, rotations, first swing, stagnant loops, Q changes, motion."""
    save(learning_curves(table, stats), outdir, "learning_curve")
    save(condition_curves(stats["curves"], "rotations"), outdir, "rotations")
    save(first_swing_ecdf(stats), outdir, "first_swing")
    if (stats["curves"]["metric"] == "giant_swing").any():
        save(giant_swing_figure(stats), outdir, "giant_swing")
    save(stagnant_figure(stats["curves"]), outdir, "stagnant_loops")
    save(condition_curves(stats["curves"], "q_change", log=True), outdir, "q_change")
    motion_figures(extra["trajectories"], extra["conditions"], outdir)
    for condition in dict.fromkeys(stats["trials"]["condition"]):
        save(typical_reward_figure(table, stats, condition), outdir, f"reward_{condition}")


# Figures of a problem other than an experiment's first are named <figure>__<problem>.
PROBLEM_SEPARATOR = "__"


def goal_task_figures(
    table: pd.DataFrame,
    stats: dict[str, pd.DataFrame],
    outdir: Path,
    extra: dict,
    *,
    learning_metric: str = "reward",
) -> None:
    """Write the Fig. 4 analogue of a task with a goal (learning curves of
    ``learning_metric``), the success curve, the first success, the stagnant loops and the
    Q changes, for each problem (the first problem's under the plain names, the others' as
    <name>__<problem>): dm_control's acrobot and cartpole, gymnasium's Acrobot-v1."""
    problems = list(dict.fromkeys(table["problem"]))
    for i, problem in enumerate(problems):
        suffix = "" if i == 0 else f"{PROBLEM_SEPARATOR}{problem}"
        rows = table[table["problem"] == problem]
        mine = {k: (v[v["problem"] == problem] if "problem" in v else v) for k, v in stats.items()}
        save(learning_curves(rows, mine, learning_metric), outdir, f"learning_curve{suffix}")
        save(condition_curves(mine["curves"], "success"), outdir, f"success{suffix}")
        label = "episode of the first success (the goal reached)"
        figure = first_swing_ecdf(mine, "first_success_episode", label)
        save(figure, outdir, f"first_success{suffix}")
        save(stagnant_figure(mine["curves"]), outdir, f"stagnant_loops{suffix}")
        figure = condition_curves(mine["curves"], "q_change", log=True)
        save(figure, outdir, f"q_change{suffix}")


def goal_figures(table, stats, outdir: Path, extra: dict) -> None:
    """Write a goal task's figures, the learning curve of the reward (dm_control's acrobot
    and cartpole; ``goal_task_figures``)."""
    goal_task_figures(table, stats, outdir, extra)


def episodic_figures(table, stats, outdir: Path, extra: dict) -> None:
    """Write the figures of a task whose episodes end early (Acrobot-v1, any gymnasium
    environment): the learning curve is steps per episode, as Sutton and Barto plot
    Acrobot-v1's (``goal_task_figures``)."""
    goal_task_figures(table, stats, outdir, extra, learning_metric="steps")


def sensitivity_heatmaps(final: pd.DataFrame, settings: pd.DataFrame, metric: str) -> plt.Figure:
    """Return per condition a heatmap (two swept keys) or a curve (one) of ``metric``."""
    data = final[final["metric"] == metric].join(settings, on="problem")
    keys = list(settings.columns)
    conditions = list(dict.fromkeys(data["condition"]))
    fig, axes = plt.subplots(
        1,
        len(conditions),
        figsize=(min(MAX_WIDTH_IN, 3.6 * len(conditions)), 3.4),
        squeeze=False,
        sharey=len(keys) < 2,
    )
    low, high = data["mean"].min(), data["mean"].max()
    for ax, condition in zip(axes[0], conditions, strict=True):
        block = data[data["condition"] == condition]
        if len(keys) >= 2:
            grid = block.pivot_table(index=keys[1], columns=keys[0], values="mean")
            sns.heatmap(
                grid.sort_index(ascending=False),
                ax=ax,
                vmin=low,
                vmax=high,
                annot=True,
                fmt=f".{ci_decimals(block)}f",
                cmap="viridis",
                cbar_kws={"label": LABELS.get(metric, metric)},
            )
        else:
            block = block.sort_values(keys[0])
            ax.errorbar(
                block[keys[0]],
                block["mean"],
                yerr=[block["mean"] - block["ci_low"], block["ci_high"] - block["mean"]],
                fmt="o-",
                capsize=3,
                color=colour(condition),
            )
            if pd.api.types.is_numeric_dtype(block[keys[0]]):
                ax.set_xticks(block[keys[0]].unique())  # the swept values, not a scale
            ax.set_xlabel(keys[0])
            ax.set_ylabel(f"{metric} (mean, 95% CI)")
        ax.set_title(condition, color=colour(condition))
    fig.tight_layout()
    return fig


def swept_settings(conditions: dict) -> pd.DataFrame:
    """Return, per problem, the values of the parameters that differ between problems."""
    rows = {}
    for problem, by_condition in conditions.items():
        cfg = next(iter(by_condition.values()))
        flat = {f"task.{k}": v for k, v in cfg["task"].items()}
        flat.update({f"agent.{k}": v for k, v in cfg["agent"].items() if k != "name"})
        rows[problem] = {k: str(v) if isinstance(v, list) else v for k, v in flat.items()}
    frame = pd.DataFrame.from_dict(rows, orient="index")
    varying = [c for c in frame.columns if frame[c].astype(str).nunique() > 1]
    return merged_settings(frame[varying])


def merged_settings(frame: pd.DataFrame) -> pd.DataFrame:
    """Return ``frame`` with columns that hold the same value in every problem (keys swept
    together, e.g. Acrobot-v1's four bin counts) as one, named by ``joint_name``."""
    kept: dict[str, list[str]] = {}
    for column in frame.columns:
        values = frame[column].astype(str)
        twin = next((k for k in kept if frame[k].astype(str).equals(values)), column)
        kept.setdefault(twin, []).append(column)
    out = frame[list(kept)]
    return out.rename(columns={k: joint_name(names) for k, names in kept.items()})


def joint_name(names: list[str]) -> str:
    """Return one label for keys set together: ``task.{theta1,theta2}_bins`` of
    ``task.theta1_bins`` and ``task.theta2_bins`` (a key alone keeps its name)."""
    if len(names) == 1:
        return names[0]
    prefix = os.path.commonprefix(names)
    suffix = os.path.commonprefix([n[len(prefix) :][::-1] for n in names])[::-1]
    middles = [n[len(prefix) : len(n) - len(suffix)] for n in names]
    return f"{prefix}{{{','.join(middles)}}}{suffix}"


def sensitivity_figures(
    table: pd.DataFrame, stats: dict[str, pd.DataFrame], outdir: Path, extra: dict
) -> None:
    """Write the sensitivity of final and learning-time reward to the swept parameters."""
    settings = swept_settings(extra["conditions"])
    for metric in ("final_reward", "learning_reward"):
        save(
            sensitivity_heatmaps(stats["final"], settings, metric), outdir, f"sensitivity_{metric}"
        )


def tuning_figure(final: pd.DataFrame, metric: str = "learning_reward") -> plt.Figure:
    """Return every tuning candidate's ``metric`` (mean, 95% CI), one panel per agent.

    Candidates are conditions ``<agent>.<candidate>`` (lsq.run.tuning); the panels share the
    axis, so the agents' best candidates can be compared too.
    """
    data = final[final["metric"] == metric].copy()
    data[["agent", "candidate"]] = data["condition"].str.split(".", n=1, expand=True)
    agents = list(dict.fromkeys(data["agent"]))
    rows = max(data.groupby("agent").size())
    fig, axes = plt.subplots(
        1,
        len(agents),
        figsize=(min(MAX_WIDTH_IN, 3.4 * len(agents)), 1.2 + 0.32 * rows),
        squeeze=False,
        sharex=True,
    )
    for ax, agent in zip(axes[0], agents, strict=True):
        block = data[data["agent"] == agent].iloc[::-1]
        y = np.arange(len(block))
        ax.errorbar(
            block["mean"],
            y,
            xerr=[block["mean"] - block["ci_low"], block["ci_high"] - block["mean"]],
            fmt="o",
            capsize=3,
            color=colour(agent),
        )
        ax.set_yticks(y, block["candidate"])
        ax.set_title(agent, color=colour(agent))
        ax.set_xlabel(f"{LABELS.get(metric, metric)} (mean, 95% CI)")
    fig.tight_layout()
    return fig


def tuning_figures(
    table: pd.DataFrame, stats: dict[str, pd.DataFrame], outdir: Path, extra: dict
) -> None:
    """Write every tuning candidate's learning reward, per agent."""
    save(tuning_figure(stats["final"]), outdir, "tuning")


def specification_curve(robust: pd.DataFrame, metric: str) -> plt.Figure:
    """Return the specification curve of one metric (lsq.analysis.robustness): every specification's
    effect, the LS-Q variant minus the best tuned baseline (mean and 95% CI, paired by
    trial), sorted, with the no-effect line; below, the choices as a dot matrix (one row
    per variant and per domain variant, a dot where the specification makes that choice).
    Filled marker: Holm-significant; open: not."""
    data = robust[robust["metric"] == metric].sort_values(["diff_mean", "problem", "variant"])
    data = data.reset_index(drop=True)
    variants = list(dict.fromkeys(robust["variant"]))
    problems = list(dict.fromkeys(robust["problem"]))
    choices = [("variant", v) for v in variants] + [("problem", p) for p in problems]
    row_in = 0.19
    fig, (top, bottom) = plt.subplots(
        2,
        1,
        figsize=(MAX_WIDTH_IN, 2.4 + row_in * len(choices) + 0.5),
        sharex=True,
        gridspec_kw={"height_ratios": [2.4, row_in * len(choices)], "hspace": 0.05},
    )
    x = np.arange(len(data))
    significant = (data["p_holm"] < 0.05).to_numpy()
    top.vlines(x, data["ci_low"], data["ci_high"], color="black", lw=1.2)
    top.scatter(x[significant], data["diff_mean"][significant], color="black", s=18, zorder=3)
    top.scatter(
        x[~significant],
        data["diff_mean"][~significant],
        facecolor="white",
        edgecolor="black",
        s=18,
        zorder=3,
    )
    top.axhline(0, color=palette.BASELINE, lw=1.2)
    better = "lower" if bool(data["lower_is_better"].iloc[0]) else "higher"
    top.set_ylabel(f"{LABELS.get(metric, metric)}\nvariant − best Q ({better} better)")
    top.set_title(f"{metric}: {len(data)} specifications, sorted by effect")
    for k, (kind, name) in enumerate(choices):
        chosen = (data[kind] == name).to_numpy()
        bottom.scatter(x[chosen], np.full(chosen.sum(), k), color="black", s=10)
    bottom.set_yticks(range(len(choices)), [name for _, name in choices])
    bottom.set_ylim(len(choices) - 0.5, -0.5)
    bottom.axhline(len(variants) - 0.5, color="grey", lw=0.8)
    bottom.set_xlabel("specification (LS-Q variant x domain variant)")
    bottom.set_xticks([])
    bottom.grid(False)
    fig.align_ylabels()
    return fig


def specification_curves(robusts: dict[str, pd.DataFrame], metric: str) -> plt.Figure:
    """Return the specification curves of one metric on several tasks side by side
    (``robusts``: task -> its robustness rows, lsq.analysis.robustness), each panel on its own
    scale (the tasks' rewards differ in unit): every specification's effect, the LS-Q
    variant minus the best tuned baseline (mean and 95% CI), sorted.  Black: both sides
    learn (filled: Holm-significant, open: not); grey: the reading does not learn; a
    cross: a negative control (no tuned baseline learns there)."""
    tasks = [t for t, r in robusts.items() if not r.empty and (r["metric"] == metric).any()]
    fig, axes = plt.subplots(
        1, max(1, len(tasks)), figsize=(MAX_WIDTH_IN, 3.0), squeeze=False, sharey=False
    )
    for ax, task in zip(axes[0], tasks, strict=False):
        data = robusts[task]
        data = data[data["metric"] == metric].sort_values(["diff_mean", "problem", "variant"])
        x = np.arange(len(data))
        learns = data["learns"].astype(bool).to_numpy()
        control = ~data["baseline_learns"].astype(bool).to_numpy()
        significant = (data["p_holm"] < 0.05).to_numpy()
        judged = learns & ~control
        colours = np.where(judged, "black", "#9A9A9A")
        ax.vlines(x, data["ci_low"], data["ci_high"], color=colours, lw=1.0)
        for mask, face in (
            (judged & significant, None),
            (~(judged & significant) & ~control, "white"),
        ):
            ax.scatter(
                x[mask],
                data["diff_mean"].to_numpy()[mask],
                facecolor=face if face else colours[mask],
                edgecolor=colours[mask],
                s=14,
                zorder=3,
            )
        ax.scatter(
            x[control], data["diff_mean"].to_numpy()[control], marker="x", color="#9A9A9A", s=14
        )
        ax.axhline(0, color=palette.BASELINE, lw=1.0)
        ax.set_title(f"{task}: {len(data)} specifications", fontsize=9)
        ax.set_xticks([])
        ax.set_xlabel("specification, sorted by effect")
    if tasks:
        better = "lower" if bool(robusts[tasks[0]]["lower_is_better"].iloc[0]) else "higher"
        axes[0][0].set_ylabel(
            f"{LABELS.get(metric, metric)}\nreading − best tuned Q ({better} better)"
        )
    fig.tight_layout()
    return fig


def robustness_figures(
    table: pd.DataFrame, stats: dict[str, pd.DataFrame], outdir: Path, extra: dict
) -> None:
    """Write one specification curve per metric of the robustness rows (lsq.analysis.robustness)."""
    robust = stats.get("robustness", pd.DataFrame())
    for metric in robust["metric"].unique() if not robust.empty else ():
        save(specification_curve(robust, metric), outdir, f"specification_curve_{metric}")


# The forest plot's marker colour by the verdict of the claim a row belongs to (the
# report's badge colours, darker), and its layout in inches.
VERDICT_COLOURS = {
    "replicates": "#2E7D32",
    "partly replicates": "#B07D00",
    "does not replicate": "#C62828",
}
UNJUDGED_COLOUR = "#6E6E6E"  # not testable, not run yet
FOREST_CAP_SD = 4.0  # the axis reaches at most this many SDs; longer intervals end in an arrow
FOREST_LINE_IN = 0.22  # one line: a family's label, a task's, or an effect
FOREST_LABEL_CHARS = 40  # a row label longer than this wraps onto a second line
FOREST_TOP_IN, FOREST_BOTTOM_IN = 0.1, 0.95  # room for the axis, its label and the legend


def verdict_colour(verdict: str) -> str:
    """Return the forest plot's colour of a claim's verdict."""
    return VERDICT_COLOURS.get(verdict, UNJUDGED_COLOUR)


def forest_lines(effects: pd.DataFrame) -> list[dict]:
    """Return the forest plot's lines, top to bottom: a family's label, a task's label
    (where the family has one), then its effects, each with its height in lines."""
    import textwrap

    lines: list[dict] = []
    family = task = None
    for row in effects.itertuples(index=False):
        if row.family != family:
            lines.append({"kind": "family", "text": row.family, "height": 1.0})
            family, task = row.family, None
        if row.task and row.task != task:
            lines.append({"kind": "task", "text": row.task, "height": 1.0})
        task = row.task
        label = textwrap.fill(row.label, FOREST_LABEL_CHARS)
        height = 1.0 + 0.75 * label.count("\n")
        lines.append({"kind": "effect", "text": label, "height": height, "row": row})
    return lines


def forest_pages(lines: list[dict], per_page: float) -> list[list[dict]]:
    """Split the lines into pages of at most ``per_page`` line heights, each page starting
    at a family's label (or, within a family longer than a page, at a task's)."""
    blocks: list[list[dict]] = []
    for line in lines:
        if line["kind"] == "family" or not blocks:
            blocks.append([])
        blocks[-1].append(line)
    pages: list[list[dict]] = [[]]
    for block in blocks:
        parts: list[list[dict]] = [[]]
        for line in block:  # a family too long for a page breaks at its tasks
            size = sum(x["height"] for x in parts[-1]) + line["height"]
            if line["kind"] == "task" and parts[-1] and size > per_page:
                parts.append([{**block[0], "text": block[0]["text"] + " (continued)"}])
            parts[-1].append(line)
        for part in parts:
            used = sum(x["height"] for x in pages[-1])
            if pages[-1] and used + sum(x["height"] for x in part) > per_page:
                pages.append([])
            pages[-1].extend(part)
    return pages


def forest_plots(effects: pd.DataFrame) -> list[plt.Figure]:
    """Return the forest plot of the claims' decisive effects: one figure per printed
    page, every effect on one standardised scale (the same on every page).

    ``effects``, in the order drawn, has columns ``family`` and ``task`` (the group labels:
    rows are grouped by claim family and task; ``task`` empty where the family has one),
    ``label``, ``effect``, ``ci_low``, ``ci_high`` (standardised, oriented so that positive
    favours the target; NaN where the effect has no scale), ``text`` (the raw effect and
    CI, printed in a column aligned with its row), ``significant`` and ``verdict`` (of the
    row's claim: the marker's colour).  Filled marker: significant; open: not.
    """
    finite = effects[["effect", "ci_low", "ci_high"]].abs().to_numpy(dtype=float)
    finite = finite[np.isfinite(finite)]
    reach = float(finite.max()) if len(finite) else 1.0
    limit = min(FOREST_CAP_SD, max(1.0, 1.08 * reach))
    per_page = (MAX_PRINT_HEIGHT_IN - FOREST_TOP_IN - FOREST_BOTTOM_IN) / FOREST_LINE_IN
    pages = forest_pages(forest_lines(effects), per_page)
    return [forest_page(page, limit, any(effects["text"].str.endswith("†"))) for page in pages]


def forest_plot(effects: pd.DataFrame) -> plt.Figure:
    """Return the forest plot's first page (:func:`forest_plots`); for a few rows, all."""
    figs = forest_plots(effects)
    for fig in figs[1:]:
        plt.close(fig)
    return figs[0]


def forest_page(lines: list[dict], limit: float, pooled: bool) -> plt.Figure:
    """Draw one page of the forest plot (its lines, the axis from -limit to limit SDs)."""
    from matplotlib.lines import Line2D
    from matplotlib.transforms import blended_transform_factory

    total = sum(line["height"] for line in lines)
    height = total * FOREST_LINE_IN + FOREST_TOP_IN + FOREST_BOTTOM_IN
    fig = plt.figure(figsize=(MAX_WIDTH_IN, height))
    left_in, plot_in = 2.95, 2.35  # labels, then the scale; the raw effects to its right
    ax = fig.add_axes(
        (
            left_in / MAX_WIDTH_IN,
            FOREST_BOTTOM_IN / height,
            plot_in / MAX_WIDTH_IN,
            total * FOREST_LINE_IN / height,
        )
    )
    ax.set_xlim(-limit, limit)
    ax.set_ylim(total, 0)
    rows = blended_transform_factory(fig.transFigure, ax.transData)
    text_x = (left_in + plot_in + 0.1) / MAX_WIDTH_IN
    ax.axvline(0, color="black", lw=1.2, zorder=1)
    y = 0.0
    for line in lines:
        centre = y + line["height"] / 2
        if line["kind"] in ("family", "task"):
            if y > 0:  # a separator above each group: heavier above a family
                family = line["kind"] == "family"
                fig.add_artist(
                    Line2D(
                        [0.005, 0.995], [y, y], transform=rows, clip_on=False,
                        color="#555" if family else "#bbb", lw=1.0 if family else 0.6,
                    )
                )  # fmt: skip
            fig.text(
                0.01 if line["kind"] == "family" else 0.035, centre, line["text"],
                transform=rows, va="center", ha="left",
                fontweight="bold" if line["kind"] == "family" else "normal",
                fontstyle="normal" if line["kind"] == "family" else "italic",
            )  # fmt: skip
        else:
            row = line["row"]
            fig.text(0.06, centre, line["text"], transform=rows, va="center", ha="left",
                     linespacing=1.0)  # fmt: skip
            fig.text(text_x, centre, row.text, transform=rows, va="center", ha="left")
            _forest_effect(ax, row, centre, limit)
        y += line["height"]
    ax.set_yticks([])
    ax.grid(True, axis="x", color="#e4e4e4")
    ax.grid(False, axis="y")
    for side in ("top", "right", "left"):
        ax.spines[side].set_visible(False)
    ax.set_facecolor("none")
    ax.set_xlabel("standardised effect (SD) ← baseline better | target better →", labelpad=2)
    handles = [
        Line2D([], [], ls="", marker="o", ms=7, color=c, label=v)
        for v, c in (*VERDICT_COLOURS.items(), ("not testable", UNJUDGED_COLOUR))
    ]
    handles.append(Line2D([], [], ls="", marker="o", ms=7, color="black", mfc="white",
                          label="open: not significant"))  # fmt: skip
    if pooled:
        handles.append(Line2D([], [], ls="", marker="$†$", ms=7, color="black",
                              label="pooled SD"))  # fmt: skip
    fig.legend(
        handles=handles, loc="lower center", ncol=3, frameon=False, handletextpad=0.2,
        columnspacing=0.9, bbox_to_anchor=(0.5, 0.0),
    )  # fmt: skip
    return fig


def _forest_effect(ax: plt.Axes, row, y: float, limit: float) -> None:
    """Draw one effect: its CI (an arrow where it runs off the axis) and its marker."""
    if not all(np.isfinite([row.effect, row.ci_low, row.ci_high])):
        return  # no scale (every trial equal in both conditions): its raw effect is text
    colour = verdict_colour(row.verdict)
    low, high = max(row.ci_low, -limit), min(row.ci_high, limit)
    ax.hlines(y, low, high, color=colour, lw=2.2, zorder=2)
    for end, cut, marker in ((row.ci_low, -limit, "<"), (row.ci_high, limit, ">")):
        if end < -limit and cut < 0 or end > limit and cut > 0:
            ax.plot(cut, y, marker, ms=6, color=colour, zorder=3, clip_on=False)
    effect = min(max(row.effect, -limit), limit)
    ax.plot(
        effect, y, "o", ms=7, zorder=4, color=colour, clip_on=False,
        markerfacecolor=colour if row.significant else "white",
    )  # fmt: skip


def expected_figures(analysis: str, conditions: list[str]) -> list[str]:
    """Return the file names that the figures of an experiment of ``analysis`` must include
    (its ``figure_names`` and ``per_condition`` patterns in ``lsq.registry``; the report
    refuses to build without them)."""
    spec = registry.analyses().get(analysis)
    if spec is None:
        return []
    names = [f"{name}.png" for name in spec.figure_names]
    for pattern in spec.per_condition:
        names += [pattern.format(c) for c in conditions]
    return names


Writer = Callable[[pd.DataFrame, dict[str, pd.DataFrame], Path, dict], None]
# The figure writers an analysis names (lsq.registry.AnalysisSpec.figures).
WRITERS: dict[str, Writer] = {
    "bandit": bandit_figures,
    "bandit_grid": bandit_grid_figures,
    "swing": swing_figures,
    "goal_task": goal_figures,
    "episodic": episodic_figures,
    "sensitivity": sensitivity_figures,
    "tuning": tuning_figures,
    "robustness": robustness_figures,
}


def figure_writers() -> dict[str, Writer]:
    """Return {analysis: its figure writer} of every analysis of ``lsq.registry`` (also
    the module attribute ``FIGURES``)."""
    return {name: WRITERS[spec.figures] for name, spec in registry.analyses().items()}


def needs_trajectories() -> set[str]:
    """Return the analyses whose figures read recorded trajectories (``NEEDS_TRAJECTORIES``)."""
    return {name for name, spec in registry.analyses().items() if spec.trajectories}


def __getattr__(name: str):
    if name == "FIGURES":
        return figure_writers()
    if name == "NEEDS_TRAJECTORIES":
        return needs_trajectories()
    raise AttributeError(f"module 'lsq.report.figures' has no attribute {name!r}")


def main(argv: list[str] | None = None) -> None:
    """Command line: the figures of one experiment."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    writers = figure_writers()
    parser.add_argument("--analysis", required=True, choices=sorted(writers))
    parser.add_argument("--table", required=True)
    parser.add_argument("--stats", required=True)
    parser.add_argument("--conditions", required=True, help="resolved configs (YAML)")
    parser.add_argument(
        "--trajectories", nargs="+", help="recorded trajectories, one file or several (swing)"
    )
    parser.add_argument("--outdir", required=True)
    parser.add_argument(
        "--colours",
        help="JSON {condition: colour} (lsq.report.palette; default: by role and order)",
    )
    args = parser.parse_args(argv)
    import json

    import yaml

    COLOURS.update(json.loads(args.colours) if args.colours else {})

    extra = {"conditions": yaml.safe_load(Path(args.conditions).read_text())}
    if args.analysis in needs_trajectories():
        if not args.trajectories:
            parser.error(f"--analysis {args.analysis} needs --trajectories")
        frames = [io.read_table(path) for path in args.trajectories]
        extra["trajectories"] = pd.concat(frames, ignore_index=True)
    outdir = Path(args.outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    writers[args.analysis](io.read_table(args.table), read_stats(args.stats), outdir, extra)
    print(f"figures -> {args.outdir}")


if __name__ == "__main__":
    main()
