"""The report's parts on hand-built data: rounding, colours, headlines, figures, captions.

The whole report, in a real browser, is checked on the smoke run (test_pipeline.py).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from lsq import precision
from lsq.analysis import claims, summary  # noqa: E402
from lsq.report import figures, palette
from lsq.report import html as report

# --- numbers rounded to their CI's precision ------------------------------------------


@pytest.mark.parametrize(
    ("half_width", "places"), [(0.034, 3), (0.34, 2), (3.4, 1), (34, 0), (340, 0), (0.0049, 4)]
)
def test_decimals_show_the_half_width_to_two_digits(half_width, places):
    assert precision.decimals(half_width) == places


def test_estimate_is_rounded_to_the_ci_and_uses_a_true_minus():
    assert precision.with_ci(-12.716775, -22.059103, -3.374448) == "−12.7 [−22.1, −3.4]"
    assert precision.with_ci(0.5, 0.0, 1.0) == "0.50 [0.00, 1.00]"
    assert precision.with_ci(-0.0001, -0.0004, 0.0002) == "−0.00010 [−0.00040, 0.00020]"


def test_a_zero_width_ci_is_printed_to_three_significant_digits():
    assert precision.with_ci(0.0, 0.0, 0.0) == "0 [0, 0]"
    assert precision.with_ci(1e-17, -1e-17, 2e-17) == "0 [0, 0]"  # rounding, not a width
    assert precision.with_ci(0.5, 0.5, 0.5 + 1e-16) == "0.5 [0.5, 0.5]"
    assert precision.with_ci(-1234.5678, -1234.5678, -1234.5678) == "−1235 [−1235, −1235]"
    assert precision.with_ci(0.25, 0.2, 0.3) == "0.250 [0.200, 0.300]"  # a true width


def test_a_signed_estimate_shows_its_plus():
    assert precision.with_ci(12.7, 3.05, 22.37, sign=True) == "+12.7 [3.0, 22.4]"
    assert precision.with_ci(0.001, -0.5, 0.5, sign=True) == "0.00 [−0.50, 0.50]"


def test_the_judges_tables_are_rounded_to_each_rows_ci():
    frame = pd.DataFrame(
        {
            "metric": ["a", "b"],
            "diff_mean": [0.0, -12.716775],
            "ci_low": [0.0, -22.059103],
            "ci_high": [1e-18, -3.374448],
            "p_holm": [1.0, 0.01],
        }  # fmt: skip
    )
    html = str(report.plain_table(frame))
    assert "0.000000" not in html and "<td>0</td>" in html
    assert "<td>−12.7</td>" in html and "<td>−22.1</td>" in html and "<td>−3.4</td>" in html


def test_the_judges_prose_rounds_to_the_ci():
    row = pd.Series(
        {"metric": "stagnant_fraction", "target": "ls_q", "other": "q", "diff_mean": 0.0,
         "ci_low": -1e-17, "ci_high": 1e-17, "p_holm": 1.0, "outcome": "no significant difference"}
    )  # fmt: skip
    assert "ls_q − q = 0 [0, 0]," in claims._describe(row)


def test_p_values_have_two_digits_or_a_bound():
    assert precision.p_value(0.0004) == "< 0.001"
    assert precision.p_value(0.66666) == "0.67"
    assert precision.p_value(float("nan")) == "—"


# --- one colour per condition ---------------------------------------------------------

CONFIG = {
    "experiments": {
        "bandit": {"target": "ls", "conditions": {c: [] for c in ("ls", "ucb1_tuned", "eps", "q")}},
        "grid": {"target": "ls", "conditions": {"ls": [], "ucb1_tuned": []}},
        "swing": {"target": "ls_q", "conditions": {c: [] for c in ("q_eg", "q_soft", "ls_q")}},
    },
    "claims": {
        "one": {"target": "ls", "baseline": "ucb1_tuned"},
        "two": {"target": "ls_q", "baselines": ["q_eg", "q_soft"]},
    },
}


def test_targets_and_baselines_get_the_strong_colours():
    colours = palette.condition_colours(CONFIG)
    assert colours["ls"] == colours["ls_q"] == palette.TARGET
    assert colours["ucb1_tuned"] == colours["q_eg"] == palette.BASELINE
    assert colours["q_soft"] == palette.SECOND_BASELINE
    assert {colours["eps"], colours["q"]}.isdisjoint(palette.STRONG)


def test_no_two_conditions_of_an_experiment_share_a_colour():
    for name in CONFIG["experiments"]:
        used = list(palette.experiment_colours(CONFIG, name).values())
        assert len(used) == len(set(used)), name


def test_adding_a_condition_keeps_every_other_colour():
    before = palette.condition_colours(CONFIG)
    bigger = {**CONFIG, "experiments": {**CONFIG["experiments"]}}
    bandit = dict(bigger["experiments"]["bandit"])
    bandit["conditions"] = {**bandit["conditions"], "eps_0.2": []}
    bigger["experiments"]["bandit"] = bandit
    after = palette.condition_colours(bigger)
    assert {k: after[k] for k in before} == before
    assert after["eps_0.2"] not in palette.experiment_colours(CONFIG, "bandit").values()


# --- headlines and decisive effects ---------------------------------------------------


def make_row(problem, metric, other, diff, low, high, p, outcome, lower_is_better=True):
    return {
        "problem": problem,
        "metric": metric,
        "target": "ls",
        "other": other,
        "diff_mean": diff,
        "ci_low": low,
        "ci_high": high,
        "p_value": p,
        "p_holm": p,
        "n": 20,
        "lower_is_better": lower_is_better,
        "outcome": outcome,
    }


def bandit_evidence():
    rows = [
        make_row("a", "regret", "ucb", -3.0, -4.0, -2.0, 0.001, "target better"),
        make_row("b", "regret", "ucb", 2.0, 1.0, 3.0, 0.002, "target worse"),
        make_row("c", "regret", "ucb", 0.1, -0.5, 0.7, 0.6, "no significant difference"),
        make_row("k10", "regret", "ucb", -9.0, -12.0, -6.0, 0.001, "target better"),
        make_row("r", "regret", "ucb", -1.23456, -2.111, -0.333, 0.01, "target better"),
        make_row("r", "regret", "other", 5.0, 4.0, 6.0, 0.001, "target worse"),
    ]
    tests = pd.DataFrame(rows)
    arms = {"a": 2, "b": 2, "c": 2, "k10": 10, "r": 2}
    return {
        "bandit": claims.Evidence("bandit", "bandit", tests, pd.DataFrame(), pd.DataFrame(), arms)
    }


CLAIM_ONE = {
    "judge": "bandit_target_vs_baseline",
    "experiments": ["bandit"],
    "target": "ls",
    "baseline": "ucb",
}


def test_claim_one_headline_counts_two_armed_problems_and_gives_the_random_one():
    evidence = bandit_evidence()
    verdict = claims.judge(CLAIM_ONE, evidence)
    view = summary.summarise(CLAIM_ONE, verdict, evidence, drawn={"r"})
    assert "significantly lower on 2 of 4 two-armed problems, higher on 1" in view.headline
    assert "ls − ucb = −1.23 [−2.11, −0.33]" in view.headline  # half-width 0.89
    assert list(view.effects["problem"]) == ["r"]
    assert set(view.evidence["problem"]) == {"a", "b", "c", "r"}  # two-armed, this baseline


def test_claim_one_without_a_random_problem_gives_the_median_one():
    evidence = bandit_evidence()
    verdict = claims.judge(CLAIM_ONE, evidence)
    view = summary.summarise(CLAIM_ONE, verdict, evidence, drawn=set())
    assert list(view.effects["problem"]) == ["r"]  # -3, -1.2, 0.1, 2: lower middle
    assert "median problem, r" in view.headline


def test_effects_are_oriented_so_that_positive_favours_the_target():
    lower = pd.Series(make_row("a", "regret", "u", -3.0, -4.0, -2.0, 0.01, "target better"))
    higher = pd.Series(
        make_row("a", "reward", "u", -3.0, -4.0, -2.0, 0.01, "target worse", lower_is_better=False)
    )
    assert summary.oriented(lower) == (3.0, 2.0, 4.0)
    assert summary.oriented(higher) == (-3.0, -4.0, -2.0)


def test_rule_gist_is_what_is_measured_and_how_it_decides():
    rule = claims._rule(claims.avoids_stagnant_loops)
    gist = summary.rule_gist(rule)
    assert gist.startswith("Being stuck is measured two ways")
    assert "Replicates: premise holds" in gist
    assert len(gist) < len(rule)


@pytest.mark.parametrize(
    ("verdicts", "line"),
    [
        (["replicates", "partly replicates", "does not replicate"],
         "holds on 1 of 3 tasks, partly on 1, fails on 1"),
        (["replicates", "replicates"], "holds on 2 of 2 tasks"),
        (["replicates", claims.NOT_TESTABLE, "does not replicate"],
         "holds on 1 of the 2 learnable tasks, fails on 1; not testable on 1 (the target does "
         "not learn)"),
        ([claims.NOT_TESTABLE, claims.NOT_TESTABLE],
         "judged on none of its 2 tasks: not testable on 2 (the target does not learn)"),
        (["does not replicate", claims.NOT_RUN], "holds on 0 of the 1 task judged, fails on 1; "
         "not run yet on 1"),
    ],
)  # fmt: skip
def test_a_family_line_counts_its_tasks_and_never_a_non_learner_as_failing(verdicts, line):
    assert summary.family_tally(verdicts) == line


def test_the_summary_tables_family_line_leaves_the_reason_to_its_rows():
    verdicts = ["replicates", claims.NOT_TESTABLE, "does not replicate"]
    assert summary.family_tally(verdicts, short=True) == (
        "holds on 1 of the 2 learnable tasks, fails on 1; not testable on 1"
    )
    assert summary.family_tally(["replicates"] * 3, short=True) == "holds on 3 of 3 tasks"


def test_robustness_line_only_with_the_studys_counts():
    verdict = claims.Verdict(claims.PARTLY, "s", "r")
    assert summary.robustness_text(verdict) == ""
    verdict.robustness = {"holds": 3, "specifications": 10, "fails": 2}
    assert summary.robustness_text(verdict) == "holds in 3 of 10 specifications, fails in 2"
    assert summary.robustness_text(verdict, short=True) == "3/10 hold, 2 fail"
    verdict.robustness = {"holds": 0, "specifications": 18, "fails": 0, "not_testable": 14}
    assert summary.robustness_text(verdict, short=True) == ("0/18 hold")
    assert summary.robustness_text(verdict).endswith(
        "fails in 0, not testable in 14 (the variant does not learn)"
    )


# --- figures: fonts, widths, the forest plot ------------------------------------------


def texts_of(fig):
    fig.canvas.draw()
    return [
        t for t in fig.findobj(matplotlib.text.Text) if t.get_text().strip() and t.get_visible()
    ]


def synthetic_curves():
    rows = []
    for problem in ("p1", "p2", "p3"):
        for condition in ("ls", "ucb1_tuned", "eps"):
            for step in (1, 10, 100, 1000):
                m = np.log(step) * (1 + len(condition) / 10)
                rows.append(
                    {
                        "problem": problem,
                        "condition": condition,
                        "step": step,
                        "metric": "regret",
                        "mean": m,
                        "ci_low": m - 1,
                        "ci_high": m + 1,
                        "n": 10,
                    }
                )
    return pd.DataFrame(rows)


@pytest.mark.parametrize("log_time", [False, True])
def test_curve_figures_are_legible_at_print_width(log_time):
    figures.COLOURS.update({"ls": palette.TARGET, "ucb1_tuned": palette.BASELINE})
    fig = figures.curve_panels(synthetic_curves(), "regret", "step", log_time=log_time)
    assert fig.get_size_inches()[0] <= figures.MAX_WIDTH_IN + 1e-9
    sizes = {t.get_text(): t.get_fontsize() for t in texts_of(fig)}
    assert min(sizes.values()) >= figures.MIN_FONT_PT, sizes
    if log_time:
        assert all(ax.get_xscale() == "log" for ax in fig.axes if ax.has_data())
    lines = {line.get_label(): line for ax in fig.axes for line in ax.get_lines()}
    assert lines["ls"].get_color() == palette.TARGET
    assert lines["ls"].get_linewidth() > lines["eps"].get_linewidth()
    figures.plt.close(fig)


def forest_effects(n_families=3, tasks=2, rows_per_task=2, verdict="replicates"):
    rows = []
    for f in range(n_families):
        for t in range(tasks):
            for r in range(rows_per_task):
                effect = (f - 1) * 0.8 + 0.1 * r
                rows.append(
                    {
                        "family": f"{f + 1}. claim {f + 1}",
                        "task": f"task {t}" if tasks > 1 else "",
                        "label": f"measure {r} vs baseline",
                        "effect": effect,
                        "ci_low": effect - 0.5,
                        "ci_high": effect + 0.5 + 5.0 * (f == 2 and r == 1),  # off the axis
                        "text": f"{effect * 10:.1f} [{effect * 10 - 5:.1f}, {f}.{t}.{r}]",
                        "significant": r == 0,
                        "verdict": verdict,
                    }
                )
    return pd.DataFrame(rows)


def forest_texts(fig):
    return {t.get_text(): t for t in texts_of(fig)}


def test_forest_plot_puts_every_effect_on_one_scale_with_its_raw_effect_on_its_row():
    effects = forest_effects()
    fig = figures.forest_plot(effects)
    (ax,) = fig.axes  # one scale for every row
    low, high = ax.get_xlim()
    assert low == pytest.approx(-high) and high == figures.FOREST_CAP_SD  # one row runs off
    assert any(np.allclose(line.get_xdata(), 0) for line in ax.get_lines())  # zero line
    texts = forest_texts(fig)
    # group labels: each family once, each task once per family
    assert all(f"{f}. claim {f}" in texts for f in (1, 2, 3))
    assert sum(t.get_text() == "task 0" for t in texts_of(fig)) == 3
    # each raw effect is printed on its row: at the height of its marker
    markers = [line for line in ax.get_lines() if line.get_marker() == "o"]
    assert len(markers) == len(effects)
    renderer = fig.canvas.get_renderer()
    for marker, row in zip(markers, effects.itertuples(), strict=True):
        _, y_marker = ax.transData.transform((0, marker.get_ydata()[0]))
        box = texts[row.text].get_window_extent(renderer)
        assert box.y0 < y_marker < box.y1, row.text
        assert box.x0 > ax.get_window_extent(renderer).x1  # in a column right of the scale
        filled = marker.get_markerfacecolor() != "white"
        assert filled == row.significant
    arrows = [line for line in ax.get_lines() if line.get_marker() == ">"]
    assert len(arrows) == 2  # family 3, measure 1, on both tasks: cut at the axis' end
    assert min(t.get_fontsize() for t in texts_of(fig)) >= figures.MIN_FONT_PT
    labels = [texts[t] for t in texts if t.startswith("measure")]
    assert max(t.get_window_extent(renderer).x1 for t in labels) < (
        ax.get_window_extent(renderer).x0
    )
    figures.plt.close(fig)


def test_forest_markers_take_their_claims_verdict_colour():
    for verdict in ("replicates", "does not replicate", claims.NOT_TESTABLE):
        fig = figures.forest_plot(forest_effects(1, 1, 1, verdict))
        (marker,) = [line for line in fig.axes[0].get_lines() if line.get_marker() == "o"]
        assert marker.get_color() == figures.verdict_colour(verdict)
        figures.plt.close(fig)
    assert figures.verdict_colour("replicates") != figures.verdict_colour("does not replicate")


def test_a_long_forest_plot_is_split_into_printed_pages_on_one_scale():
    effects = forest_effects(n_families=6, tasks=3, rows_per_task=4)  # 72 rows
    pages = figures.forest_plots(effects)
    assert len(pages) > 1
    for fig in pages:
        width, height = fig.get_size_inches()
        assert width == figures.MAX_WIDTH_IN and height <= figures.MAX_PRINT_HEIGHT_IN
        assert fig.axes[0].get_xlim() == pages[0].axes[0].get_xlim()
    drawn = sum(sum(line.get_marker() == "o" for line in fig.axes[0].get_lines()) for fig in pages)
    assert drawn == len(effects)
    for fig in pages:
        figures.plt.close(fig)
    # every page starts at a family's label; a family longer than a page at a task's
    lines = figures.forest_lines(effects)
    for page in figures.forest_pages(lines, per_page=20):
        assert page[0]["kind"] == "family"
        assert sum(line["height"] for line in page) <= 20
    long_family = figures.forest_lines(forest_effects(1, 4, 6))
    split = figures.forest_pages(long_family, per_page=20)
    assert [p[0]["text"] for p in split[1:]] == ["1. claim 1 (continued)"] * (len(split) - 1)
    assert all(p[1]["kind"] == "task" for p in split)
    few = figures.forest_plots(effects.head(3))
    assert len(few) == 1
    figures.plt.close(few[0])


def test_every_figure_an_analysis_must_have_has_its_own_caption():
    for analysis in figures.FIGURES:
        for name in figures.expected_figures(analysis, ["ls_q", "q_egreedy"]):
            stem = name.rsplit(".", 1)[0]
            text = report.caption("an_experiment", stem)
            assert not text.startswith("Figure ``"), stem  # the generic fallback
            assert "``an_experiment``" in text


def test_keys_swept_together_are_one_setting_in_the_sensitivity_figure():
    # Acrobot-v1's bins sweep sets its four bin counts together: one axis, not a diagonal
    conditions = {
        f"bins{n}": {"q": {"task": {"theta1_bins": n, "theta2_bins": n, "dtheta1_bins": n,
                                    "dtheta2_bins": n, "torques": [-1.0, 1.0]},
                           "agent": {"name": "q", "alpha": 0.1}}}
        for n in (5, 6, 7)
    }  # fmt: skip
    settings = figures.swept_settings(conditions)
    assert list(settings.columns) == ["task.{theta1,theta2,dtheta1,dtheta2}_bins"]
    assert settings.iloc[:, 0].tolist() == [5, 6, 7]
    final = pd.DataFrame(
        {"problem": list(conditions), "condition": "q", "metric": "final_reward",
         "mean": [-200.0, -150.0, -180.0], "ci_low": -250.0, "ci_high": -100.0}
    )  # fmt: skip
    fig = figures.sensitivity_heatmaps(final, settings, "final_reward")
    (ax,) = fig.axes
    assert ax.get_xlabel() == "task.{theta1,theta2,dtheta1,dtheta2}_bins"
    assert ax.get_xticks().tolist() == [5, 6, 7]
    figures.plt.close(fig)


# --- embedding and missing figures ----------------------------------------------------


def test_embedded_png_is_shown_at_its_size_in_inches(tmp_path):
    fig = figures.plt.figure(figsize=(4, 2))
    path = tmp_path / "f.png"
    fig.savefig(path, dpi=figures.DPI)
    figures.plt.close(fig)
    assert report.figure_dpi(path) == pytest.approx(figures.DPI, rel=0.01)
    tag = report.embed_png(path, alt='a "quoted" alt', dpi=report.figure_dpi(path))
    assert 'width="384" height="192"' in tag  # 4 x 2 in at 96 CSS px per inch
    assert 'alt="a &quot;quoted&quot; alt"' in tag


def test_gif_size_is_read_from_its_header(tmp_path):
    path = tmp_path / "m.gif"
    Image.new("RGB", (30, 20)).save(path)
    assert report.image_size(path.read_bytes()) == (30, 20)


def test_a_missing_figure_is_named(tmp_path):
    directory = tmp_path / "figures" / "swing"
    directory.mkdir(parents=True)
    for name in figures.expected_figures("swing", ["ls_q"]):
        if name != "reward_ls_q.png":
            Image.new("RGB", (4, 4)).save(directory / name)
    with pytest.raises(report.MissingFigure, match="reward_ls_q.png of experiment swing"):
        report.experiment_figures(tmp_path, "swing", "swing", ["ls_q"])


def test_a_target_that_does_not_learn_is_headlined_by_its_gain():
    gains = pd.DataFrame(
        [
            {
                "experiment": "swing",
                "problem": "default",
                "condition": "ls_q",
                "metric": "gain_over_random",
                "mean": -1.234,
                "ci_low": -3.0,
                "ci_high": 0.6,
                "n": 4,
            }
        ]
    )
    verdict = claims.Verdict(claims.NOT_TESTABLE, "s", "r", details=gains)
    claim = {"judge": "learns_faster", "experiments": ["swing"], "target": "ls_q"}
    view = summary.summarise(claim, verdict, {})
    assert "gain over the random level" in view.headline
    assert "−1.2 [−3.0, 0.6]" in view.headline and "not above zero" in view.headline
    assert view.short == "ls_q not shown to learn: gain over random −1.2 [−3.0, 0.6]"
    row = view.effects.iloc[0]
    assert (row["other"], row["outcome"]) == ("random level", "no significant difference")
    assert summary.oriented(row) == (-1.234, -3.0, 0.6)


def test_the_summary_headline_is_the_first_sentence_without_holm_p():
    headline = (
        "Fraction stuck: ls − a = 0.50 [0.00, 1.00] (Holm p = 0.54); ls − b = 0.25 "
        "[−0.50, 0.75] (Holm p < 0.001). Fraction of episodes: ls − a = 0.0 [0.0, 0.0]."
    )
    assert summary.short_headline(headline) == (
        "Fraction stuck: ls − a = 0.50 [0.00, 1.00]; ls − b = 0.25 [−0.50, 0.75]."
    )
    view = summary.ClaimSummary(pd.DataFrame(), headline, pd.DataFrame())
    assert view.short == summary.short_headline(headline)


@pytest.mark.parametrize(
    ("statement", "short"),
    [
        ("LS beats UCB (Oyo and Takahashi 2013).", "LS beats UCB."),
        ("Q gets stuck; LS-Q escapes (fraction stuck, time to first swing).",
         "Q gets stuck; LS-Q escapes."),
        ("LS-Q (our reading) learns faster. It needs no tuning (alpha).",
         "LS-Q (our reading) learns faster."),
        ("No parenthesis here.", "No parenthesis here."),
    ],
)  # fmt: skip
def test_the_summary_tables_statement_is_its_first_sentence_without_its_closing_parenthesis(
    statement, short
):
    assert summary.short_statement(statement) == short
