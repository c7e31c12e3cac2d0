"""Calibration search: candidate giant-swing domains and their five criteria, screened in stages.

    python -m lsq.studies.swing_search --spec docs/data/giant_swing_search.json \
        --out docs/data/giant_swing_search.csv

The spec (JSON) holds ``base`` (GiantSwingTaskConfig fields every candidate starts
from, e.g. the physics step) and ``candidates``: a list of objects, each a set of knob
values, or ``{"grid": {knob: [values, ...]}}`` for every combination.  Knobs are the
physically meaningful parameters of a hobby-servo gymnast robot (``KNOBS``, with the
range each may take); anything else, an empty list of values or a value out of its range
is refused with the key named.

Stages (one process, cheapest first, each candidate on the search's own seeds SEARCH_SEED,
never an experiment's):

1. criterion 2 screen: ``screen_random`` episodes of uniformly random actions; fails if
   fewer than 90% have no full rotation; then the same episodes at half the physics step
   (``step_converged``: the Wilson 95% CIs of the no-rotation fraction overlap and a
   Kolmogorov-Smirnov test of the max-amplitude distributions does not reject at 1%; the
   timestep study found today's domain not converged at 5 ms, docs/giant_swing.md); a
   candidate passes only if converged;
2. learning screen: epsilon-greedy Q-learning (lsq.td, default parameters), ``screen_trials``
   x ``screen_episodes``; continues if at least ``screen_share`` of the last 10 episodes'
   (trial, episode) pairs are giant-swing episodes;
3. the full criteria: 1 (``stability_seeds`` x 10,000 random control steps), 2 (200
   episodes), 3 (reference controller) and 5 (20 trials x 100 episodes).

With a ``tuning`` entry in the spec (the fifth pass) criterion 5's agent is not fixed:
each candidate domain first replicates the DAG's equal tuning of epsilon-greedy Q-learning
on it (``tune``: every combination of ``tuning.grid`` for ``trials`` x ``episodes`` on the
search's own tuning seed, the best mean of ``metric``, lsq.run.tuning's rule), and the
screen and criterion 5 run that pick; ``criterion_5_seeds`` lists the seeds whose
``learn_trials`` each criterion 5 pools, and ``pick.min_wilson_low`` asks the pooled
Wilson 95% lower bound of ``giant_swing_at_end`` to reach it as well.

Every candidate gets a row in the CSV (appended as it finishes, so an interrupted search
keeps what it measured).  The default is picked by ``pick``: among the candidates that
pass all criteria, the one closest to today's parameters (``distance``: the sum over knobs
of |ln(value / today's)|, targets |difference| / 90 deg, bins |ln ratio|); if none
passes, the one nearest to passing (``pick``).
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import time
from dataclasses import asdict, replace
from functools import cache
from pathlib import Path

import numpy as np
from scipy import stats as scipy_stats

from lsq.studies import swing_calibration as calibrate
from lsq.studies.common import random_episodes, wilson
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.engine import SimulationDiverged
from lsq.td.config import QEpsilonGreedyConfig
from lsq.validation import ConfigError

SEARCH_SEED = 20121211  # the search's seeds; criterion 5 in calibrate uses TUNING_SEED
SEARCH_TUNING_SEED = 20121212  # the fifth pass's replica of the equal tuning (``tune``)
SPEC_KEYS = ("base", "candidates", "tuning", "criterion_5_seeds", "pick")
TUNING_KEYS = ("grid", "trials", "episodes", "metric", "seed")
# knob: (low, high) over which a small humanoid with hobby servos is plausible
KNOBS = {
    "servo_torque_limit": (0.2, 1.5),  # N m, hobby servos of compact humanoids
    "servo_kp": (0.5, 10.0),  # N m / rad
    "servo_kv": (0.0, 0.5),  # N m s / rad
    "bar_damping": (0.0, 0.05),  # N m s / rad
    "joint_damping": (0.0, 0.05),  # N m s / rad
    "arm_mass": (0.05, 0.5),  # kg
    "torso_mass": (0.2, 1.0),  # kg
    "leg_mass": (0.1, 0.8),  # kg
    "arm_length": (0.08, 0.2),  # m
    "torso_length": (0.08, 0.2),  # m
    "leg_length": (0.08, 0.25),  # m
    "control_period": (0.02, 0.2),  # s
    "shoulder_targets_deg": (-150.0, 150.0),  # each target, deg
    "hip_targets_deg": (-150.0, 150.0),  # each target, deg
    "bar_angle_bins": (4, 36),
    "timestep": (0.0025, 0.02),  # s, physics step (a control period must be a multiple)
    "bar_speed_edges": (0.5, 50.0),  # each edge, rad/s (the state's speed classes)
    # the baseline's own parameters (criterion 5: "with parameters tuned on tuning seeds"),
    # epsilon-greedy Q-learning's defaults otherwise (config/hydra/agent/q_egreedy.yaml)
    "agent.alpha": (0.01, 1.0),
    "agent.gamma": (0.5, 0.999),
    "agent.epsilon": (0.0, 0.5),
}
# categorical knobs: the values each may take (third pass: the tabular state and the reward)
CHOICES = {
    "state_angle": ("hands", "toe"),
    "include_posture": (True, False),
    "velocity_sign": (True, False),
    "reward": ("height", "rotation"),
}
AGENT_DEFAULTS = {"alpha": 0.1, "gamma": 0.9, "epsilon": 0.1}
# The parameters the search departs from (``today_domain()``): the domain before the search,
# every knob pinned whatever the defaults become: the task variant TODAY_TASK, read from its
# config when first asked for (importing the search starts no Hydra).
TODAY_TASK = "giant_swing_hard"  # config/hydra/task/giant_swing_hard.yaml


@cache
def today_domain() -> GiantSwingTaskConfig:
    """Return the task variant TODAY_TASK as Hydra composes it (lsq.run.config), its only source."""
    from omegaconf import OmegaConf

    from lsq.run import config as lsq_config

    lsq_config.register()
    return OmegaConf.to_object(lsq_config.compose([f"task={TODAY_TASK}"]).task)


COLUMNS = [
    "candidate", "changes", "distance", "stage", "random_no_rotation", "amplitude_median_deg",
    "random_no_rotation_half_step", "amplitude_median_half_step_deg", "amplitude_ks_p",
    "step_converged", "screen_giant_swing",
    "screen_rotating", "stable", "max_energy_over_upright", "no_rotation_200",
    "controller_first_rotation_s", "giant_swing_at_end", "median_first_giant_swing_episode",
    "final_reward", "passed", "failed", "wall_s",
    # the fifth pass: the tuned agent, the tuning's means, criterion 5 per seed and pooled
    "tuned_agent", "tuning_means", "giant_swing_at_end_by_seed", "giant_swing_at_end_ci_low",
    "learn_trials",
]  # fmt: skip


def _check_value(key: str, value) -> None:
    if key in CHOICES:
        if value not in CHOICES[key] or type(value) is not type(CHOICES[key][0]):
            raise ConfigError(f"search: {key}={value!r} is not one of {list(CHOICES[key])}")
        return
    low, high = KNOBS[key]
    values = value if isinstance(value, list) else [value]
    if isinstance(value, list) and not value:
        raise ConfigError(f"search: {key} has an empty list of targets")
    for v in values:
        if not isinstance(v, (int, float)) or not low <= v <= high:
            raise ConfigError(f"search: {key}={value!r} is out of range [{low}, {high}]")


def _names() -> list[str]:
    return sorted([*KNOBS, *CHOICES])


def candidates(spec: dict) -> list[dict]:
    """Return the spec's candidates as dicts of knob values (validated, grids expanded)."""
    unknown = sorted(set(spec) - set(SPEC_KEYS))
    if unknown:
        raise ConfigError(f"search spec: unknown key(s) {unknown} (keys: {list(SPEC_KEYS)})")
    tuning = tuning_spec(spec)
    seeds = spec.get("criterion_5_seeds", [SEARCH_SEED])
    if not isinstance(seeds, list) or not seeds or not all(type(x) is int for x in seeds):
        raise ConfigError(f"search spec: criterion_5_seeds={seeds!r} is not a list of seeds")
    rule = spec.get("pick", {})
    if not isinstance(rule, dict) or set(rule) - {"min_wilson_low"}:
        raise ConfigError(f"search spec: pick={rule!r} takes only min_wilson_low")
    low = rule.get("min_wilson_low", 0.0)
    if not isinstance(low, (int, float)) or not 0.0 <= low <= 1.0:
        raise ConfigError(f"search spec: pick.min_wilson_low={low!r} is not in [0, 1]")
    items = spec.get("candidates")
    if not items:
        raise ConfigError("search spec: candidates is empty")
    out = []
    for item in items:
        if set(item) == {"grid"}:
            grid = item["grid"]
            if not grid:
                raise ConfigError("search spec: grid is empty")
            for key, values in grid.items():
                if key not in KNOBS and key not in CHOICES:
                    raise ConfigError(f"search: unknown parameter {key!r} (knobs: {_names()})")
                if not isinstance(values, list) or not values:
                    raise ConfigError(f"search: {key} has an empty range")
            keys = list(grid)
            out += [
                dict(zip(keys, combo, strict=True)) for combo in itertools.product(*grid.values())
            ]
        else:
            out.append(dict(item))
    for candidate in out:
        for key, value in candidate.items():
            if key not in KNOBS and key not in CHOICES:
                raise ConfigError(f"search: unknown parameter {key!r} (knobs: {_names()})")
            _check_value(key, value)
            if tuning and key in tuning["grid"]:
                raise ConfigError(f"search: {key} is both a candidate's and the tuning's")
    return out


def tuning_spec(spec: dict) -> dict | None:
    """Return the spec's ``tuning`` with its defaults (module docstring), or None; refuse
    an unknown key, a grid over anything but the agent's knobs, an empty range, a size
    below one or a metric that is not a summary of the giant swing (lsq.analysis.stats),
    naming it."""
    from lsq.analysis.stats import ANALYSES

    tuning = spec.get("tuning")
    if tuning is None:
        return None
    if not isinstance(tuning, dict):
        raise ConfigError(f"search spec: tuning={tuning!r} is not a mapping")
    unknown = sorted(set(tuning) - set(TUNING_KEYS))
    if unknown:
        raise ConfigError(f"search spec: tuning has unknown key(s) {unknown}")
    grid = tuning.get("grid")
    if not isinstance(grid, dict) or not grid:
        raise ConfigError("search spec: tuning.grid is empty")
    for key, values in grid.items():
        if not key.startswith("agent.") or key not in KNOBS:
            agents = [k for k in KNOBS if k.startswith("agent.")]
            raise ConfigError(f"search spec: tuning.grid key {key!r} is not one of {agents}")
        if not isinstance(values, list) or not values:
            raise ConfigError(f"search spec: tuning.grid {key} has an empty range")
        for value in values:
            _check_value(key, value)
    out = {"trials": 10, "episodes": 30, "metric": "learning_reward", "seed": SEARCH_TUNING_SEED}
    out.update(tuning)
    for key in ("trials", "episodes"):
        if type(out[key]) is not int or out[key] < (1 if key == "trials" else 2):
            raise ConfigError(f"search spec: tuning.{key}={out[key]!r} is too small or not an int")
    names = [summary.name for summary in ANALYSES["swing"].summaries]
    if out["metric"] not in names:
        raise ConfigError(f"search spec: tuning.metric={out['metric']!r} is not one of {names}")
    if type(out["seed"]) is not int:
        raise ConfigError(f"search spec: tuning.seed={out['seed']!r} is not an int")
    return out


def tune(
    cfg: GiantSwingTaskConfig, tuning: dict, *, agent: dict | None = None, threads: int = 1
) -> dict:
    """Replicate the DAG's equal tuning of epsilon-greedy Q-learning on domain ``cfg``.

    Every combination of ``tuning["grid"]`` (on top of ``agent``, {name: value}) learns for
    ``trials`` x ``episodes`` (the first random, 1000 steps, from hanging still: the
    swing_tuning experiment's protocol), every combination on the same trial seeds of
    ``tuning["seed"]`` (as the DAG's conditions share theirs), stacked in one engine; the
    pick is lsq.run.tuning.select's: the best mean over trials of the summary ``metric``, in
    its direction, the first of ties.  Returns the pick's agent parameters, every
    combination's mean and the wall time.
    """
    import pandas as pd

    from lsq import seeding
    from lsq.analysis.stats import ANALYSES
    from lsq.run import tuning as equal_tuning
    from lsq.td.learn import run_chunks

    start = time.perf_counter()
    task = replace(cfg, episodes=tuning["episodes"], episode_steps=1000, random_episodes=1,
                   greedy_evaluations=0)  # fmt: skip
    keys = list(tuning["grid"])
    combos = [
        {**(agent or {}), **{k[len("agent.") :]: v for k, v in zip(keys, values, strict=True)}}
        for values in itertools.product(*tuning["grid"].values())
    ]
    seeds = seeding.trial_seeds(tuning["seed"], 0, tuning["trials"])
    ids = list(range(tuning["trials"]))
    items = [(task, QEpsilonGreedyConfig(**combo), seeds, ids) for combo in combos]
    tables = run_chunks(items, threads=threads)
    metric = tuning["metric"]
    summary = next(s for s in ANALYSES["swing"].summaries if s.name == metric)
    names = [str(i) for i in range(len(combos))]  # the combinations as lsq.run.tuning's conditions
    trials = pd.concat(
        [pd.DataFrame({"condition": name, metric: summary.compute(table).to_numpy()})
         for name, table in zip(names, tables, strict=True)]
    )  # fmt: skip
    lower = equal_tuning.lower_is_better("swing", metric)
    chosen = equal_tuning.select(trials, {"search": {n: [] for n in names}}, metric, lower)
    rows = chosen["search"]["candidates"]
    return {
        "selected": combos[int(chosen["search"]["selected"])],
        "means": [
            {**combo, metric: round(row["mean"], 2)}
            for combo, row in zip(combos, rows, strict=True)
        ],
        "wall_s": round(time.perf_counter() - start, 1),
    }


def pooled_learnability(results: list[dict]) -> dict:
    """Return criterion 5 over several seeds' ``calibrate.learnability`` results (their
    trials pooled): the fraction, its Wilson CI, the median first episode, passed."""
    at_end = [x for r in results for x in r["giant_swing_at_end_per_trial"]]
    first = [x for r in results for x in r["first_giant_swing_episode_per_trial"]]
    trials = len(at_end)
    pooled = {
        "trials": trials,
        "episodes": results[0]["episodes"],
        "seed": [r["seed"] for r in results],
        "first_trial": [r["first_trial"] for r in results],
        "agent": results[0]["agent"],
        "giant_swing_at_end": float(np.mean(at_end)),
        "giant_swing_at_end_ci": wilson(int(round(sum(at_end))), trials),
        "median_first_giant_swing_episode": float(np.median(first)),
        "final_reward": float(np.mean([r["final_reward"] for r in results])),
    }
    pooled["passed"] = calibrate.learned(
        pooled["giant_swing_at_end"], pooled["median_first_giant_swing_episode"], trials
    )
    return pooled


def distance(
    cfg: GiantSwingTaskConfig, today: GiantSwingTaskConfig | None = None, agent: dict | None = None
) -> float:
    """Return how far ``cfg``'s knobs (and ``agent``'s, {name: value}) are from ``today``'s
    (default ``today_domain()``) and the agent defaults (module docstring)."""
    today = today or today_domain()
    total = 0.0
    for key, value in (agent or {}).items():
        total += abs(math.log(max(value, 1e-4) / max(AGENT_DEFAULTS[key], 1e-4)))
    for key in CHOICES:
        total += float(getattr(cfg, key) != getattr(today, key))
    # the physics step is numerics, not the robot: it adds nothing to the distance
    for key in [k for k in KNOBS if not k.startswith("agent.") and k != "timestep"]:
        a, b = getattr(cfg, key), getattr(today, key)
        if isinstance(a, list) and not b:  # speed edges: 1 for adding speed classes at all
            total += float(bool(a))
        elif isinstance(a, list):
            if len(a) != len(b):
                total += 1.0 + sum(abs(x) for x in a) / 90.0
            else:
                total += sum(abs(x - y) for x, y in zip(a, b, strict=True)) / 90.0
        elif a != b:
            total += abs(math.log(max(a, 1e-4) / max(b, 1e-4)))
    return round(total, 4)


def evaluate(
    cfg: GiantSwingTaskConfig,
    *,
    agent=None,
    screen_random: int = 100,
    screen_trials: int = 16,
    screen_episodes: int = 60,
    screen_share: float = 0.3,
    stability_seeds: int = 20,
    learn_trials: int = 20,
    seed: int = SEARCH_SEED,
    tuning: dict | None = None,
    criterion_5_seeds: list[int] | None = None,
) -> dict:
    """Return one candidate's row (stages in the module docstring); ``agent``: criterion
    5's epsilon-greedy parameters, {name: value} (None: CRITERION_5_AGENT's), or with
    ``tuning`` (``tuning_spec``) those the tuning starts from."""
    start = time.perf_counter()
    row: dict = {"stage": 1, "passed": False, "failed": ""}
    try:
        half = replace(cfg, timestep=cfg.timestep / 2)
        rotated, amplitude = random_episodes(cfg, trials=screen_random // 2, episodes=2, seed=seed)
        row["random_no_rotation"] = float(1 - rotated.mean())
        row["amplitude_median_deg"] = round(float(np.median(amplitude)), 1)
        if row["random_no_rotation"] < 0.9:
            row["failed"] = "2 (screen)"
            return row
        # the same random episodes at half the physics step: is the step converged?
        rotated_h, amplitude_h = random_episodes(
            half, trials=screen_random // 2, episodes=2, seed=seed
        )
        row["random_no_rotation_half_step"] = float(1 - rotated_h.mean())
        row["amplitude_median_half_step_deg"] = round(float(np.median(amplitude_h)), 1)
        n = len(rotated)
        ci = wilson(int(n - rotated.sum()), n)
        ci_h = wilson(int(n - rotated_h.sum()), n)
        ks = scipy_stats.ks_2samp(amplitude, amplitude_h).pvalue
        row["amplitude_ks_p"] = round(float(ks), 4)
        row["step_converged"] = bool(ci[0] <= ci_h[1] and ci_h[0] <= ci[1] and ks > 0.01)
        row["stage"] = 2
        if tuning is not None:
            tuned = tune(cfg, tuning, agent=agent)
            row["tuned_agent"] = json.dumps(tuned["selected"], sort_keys=True)
            row["tuning_means"] = json.dumps(tuned["means"])
            agent = tuned["selected"]
        agent = QEpsilonGreedyConfig(**agent) if agent else None
        screen = calibrate.learnability(
            cfg,
            agent=agent, trials=screen_trials, episodes=screen_episodes, seed=seed, threads=1,
            final_fraction=10 / screen_episodes,
        )  # fmt: skip
        row["screen_giant_swing"] = screen["giant_swing_episodes_at_end"]
        row["screen_rotating"] = screen["rotating_episodes_at_end"]
        if screen["giant_swing_episodes_at_end"] < screen_share:
            row["failed"] = "5 (screen)"
            return row
        row["stage"] = 3
        stability = calibrate.check_stability(cfg, trials=stability_seeds, seed=seed, threads=1)
        random = calibrate.random_rotation_fraction(
            cfg, trials=100, episodes=2, seed=seed, threads=1
        )
        controller = calibrate.controller_check(cfg)
        per_seed = [
            calibrate.learnability(cfg, agent=agent, trials=learn_trials, seed=s, threads=1)
            for s in (criterion_5_seeds or [seed])
        ]
        learn = pooled_learnability(per_seed)
        verdicts = calibrate.criteria(stability, random, controller, learn)
        row.update(
            stable=stability["diverged"] is None,
            max_energy_over_upright=round(stability["max_energy_over_upright"], 3),
            no_rotation_200=random["no_rotation_fraction"],
            controller_first_rotation_s=controller["first_rotation_s"],
            giant_swing_at_end=learn["giant_swing_at_end"],
            median_first_giant_swing_episode=learn["median_first_giant_swing_episode"],
            final_reward=round(learn["final_reward"], 1),
            giant_swing_at_end_by_seed=json.dumps([r["giant_swing_at_end"] for r in per_seed]),
            giant_swing_at_end_ci_low=round(learn["giant_swing_at_end_ci"][0], 4),
            learn_trials=learn["trials"],
        )
        failed = [name for name, v in verdicts.items() if not v["passed"]]
        if not row["step_converged"]:
            failed.append("step")
        row["failed"] = ",".join(failed)
        row["passed"] = not failed
    except SimulationDiverged as error:
        row["failed"] = f"1 (diverged: {str(error)[:60]})"
    finally:
        row["wall_s"] = round(time.perf_counter() - start, 1)
    return row


def pick(rows: list[dict], min_wilson_low: float = 0.0) -> dict | None:
    """Return the default: the passing candidate closest to today's (with
    ``min_wilson_low``, one whose criterion-5 Wilson lower bound reaches it); if none, among
    those that reached the furthest stage (converged at their step, where any is), the one
    the learning screen rates best (giant-swing share, then rotating share), then the
    closest.  (The no-pass rule was fixed after the first candidates had failed the
    learning screen; docs/giant_swing.md.)"""
    if not rows:
        return None

    def low(row) -> float:
        value = row.get("giant_swing_at_end_ci_low")
        return float(value) if value not in (None, "") else 1.0  # earlier passes: no bound

    passing = [r for r in rows if str(r["passed"]) == "True" and low(r) >= min_wilson_low]
    if passing:
        return min(passing, key=lambda r: float(r["distance"]))
    furthest = max(int(r["stage"]) for r in rows)
    pool = [r for r in rows if int(r["stage"]) == furthest]
    pool = [r for r in pool if str(r.get("step_converged")) == "True"] or pool

    def number(value) -> float:
        return float(value) if value not in (None, "") else -1.0

    return min(
        pool,
        key=lambda r: (
            -number(r.get("screen_giant_swing")),
            -number(r.get("screen_rotating")),
            float(r["distance"]),
        ),
    )


def run(
    spec: dict, out: Path, *, log=print, shard: tuple[int, int] = (0, 1), **sizes
) -> list[dict]:
    """Evaluate every candidate of ``spec`` not already in ``out`` (with ``shard`` (k, n),
    only the candidates whose index is k modulo n, numbered by their index in the spec);
    append rows; return all."""
    base = dict(spec.get("base", {}))
    unknown = sorted(set(base) - set(asdict(today_domain())))
    if unknown:
        raise ConfigError(f"search spec: base has unknown parameter(s) {unknown}")
    items = candidates(spec)
    tuning = tuning_spec(spec)
    seeds = spec.get("criterion_5_seeds")
    done = {}
    if out.exists():
        with out.open() as f:
            done = {r["changes"]: r for r in csv.DictReader(f)}
    else:
        out.parent.mkdir(parents=True, exist_ok=True)
        with out.open("w", newline="") as f:
            csv.writer(f).writerow(COLUMNS)
    rows = list(done.values())
    for i, changes in enumerate(items):
        key = json.dumps(changes, sort_keys=True)
        if key in done or i % shard[1] != shard[0]:
            continue
        task = {k: v for k, v in changes.items() if not k.startswith("agent.")}
        agent = {k[len("agent.") :]: v for k, v in changes.items() if k.startswith("agent.")}
        cfg = replace(today_domain(), **{**base, **task})
        row = {"candidate": i, "changes": key, "distance": distance(cfg, agent=agent)}
        row.update(evaluate(cfg, agent=agent, tuning=tuning, criterion_5_seeds=seeds, **sizes))
        rows.append(row)
        with out.open("a", newline="") as f:
            csv.DictWriter(f, COLUMNS, restval="").writerow(row)
        log(f"[{i + 1}/{len(items)}] {key}: {row}")
    return rows


def markdown(csv_path: Path) -> str:
    """Return the search's CSV as the Markdown table of docs/giant_swing.md."""
    with csv_path.open() as f:
        rows = list(csv.DictReader(f))

    def cell(row, key, digits=3):
        value = row.get(key, "")
        try:
            return f"{float(value):.{digits}g}"
        except ValueError:
            return value or "-"

    tuned = any(r.get("tuned_agent") for r in rows)  # the fifth pass: two more columns
    lines = [
        "| # | changes from the spec's base | distance | random: no rotation "
        "(step / half step) | amplitude median deg (step / half, KS p) | converged | screen: "
        "giant swing / rotating | 1 | 3: first rotation s | 5: at end / median first | "
        "failed | wall s |"
        + (" tuned agent (the tuning's means) | 5: at end by seed, Wilson low |" if tuned else ""),
        "|" + "---|" * (14 if tuned else 12),
    ]
    for r in rows:
        changes = ", ".join(f"{k}={v}" for k, v in json.loads(r["changes"]).items()) or "(none)"
        extra = ""
        if tuned:
            agent = json.loads(r["tuned_agent"]) if r.get("tuned_agent") else {}
            means = json.loads(r["tuning_means"]) if r.get("tuning_means") else []
            chosen = ", ".join(f"{k} {v}" for k, v in agent.items() if k != "gamma") or "-"
            tried = "; ".join(
                " ".join(f"{k} {v}" for k, v in m.items() if k not in ("gamma", "learning_reward"))
                + f": {m.get('learning_reward', '')}"
                for m in means
            )
            seeds = r.get("giant_swing_at_end_by_seed") or "-"
            extra = f" {chosen} ({tried}) | {seeds}, {cell(r, 'giant_swing_at_end_ci_low')} |"
        lines.append(
            f"| {r['candidate']} | {changes} | {cell(r, 'distance')} | "
            f"{cell(r, 'random_no_rotation')} / {cell(r, 'random_no_rotation_half_step')} | "
            f"{cell(r, 'amplitude_median_deg', 4)} / {cell(r, 'amplitude_median_half_step_deg', 4)}"
            f" ({cell(r, 'amplitude_ks_p', 2)}) | {r.get('step_converged') or '-'} | "
            f"{cell(r, 'screen_giant_swing')} / {cell(r, 'screen_rotating')} | "
            f"{r.get('stable') or '-'} | {cell(r, 'controller_first_rotation_s')} | "
            f"{cell(r, 'giant_swing_at_end')} / {cell(r, 'median_first_giant_swing_episode')} | "
            f"{r['failed'] or 'none'} | {cell(r, 'wall_s', 4)} |" + extra
        )
    return "\n".join(lines)


def plot(
    csv_path: Path,
    png: Path,
    first_pass: Path | None = None,
    base: dict | None = None,
    min_wilson_low: float = 0.0,
) -> None:
    """Draw where the feasible region lies, against the servo torque limit: left, criterion
    2 (random episodes without a full rotation; the line at 0.9), with ``first_pass``'s
    candidates (implicitfast at 5 ms) in grey; right, the learning screen (share of the last
    10 episodes' (trial, episode) pairs that rotate, and that are giant-swing episodes;
    the screen's threshold 0.3); filled: the step converged; green ring: passed.  ``base``:
    the spec's base (a candidate without a torque change has the base's torque)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    hard_torque = today_domain().servo_torque_limit

    def torque_of(rows, default=hard_torque):
        changes = rows["changes"].map(json.loads)
        return changes.map(lambda c: c.get("servo_torque_limit", default))

    rows = pd.read_csv(csv_path)
    torque = torque_of(rows, (base or {}).get("servo_torque_limit", hard_torque))
    converged = rows.get("step_converged", pd.Series(False, index=rows.index)).astype(str) == "True"
    passed = rows["passed"].astype(str) == "True"
    tuned = "tuned_agent" in rows and rows["tuned_agent"].notna().any()
    fig, axes = plt.subplots(1, 3 if tuned else 2, figsize=(15 if tuned else 10, 3.8))
    left, right = axes[0], axes[1]
    if first_pass is not None and first_pass.exists():
        old = pd.read_csv(first_pass)
        left.scatter(torque_of(old), old["random_no_rotation"], color="grey", marker="s",
                     label="an earlier pass (--first-pass)")  # fmt: skip
    left.scatter(torque[converged], rows["random_no_rotation"][converged], color="tab:blue",
                 label="RK4, converged")  # fmt: skip
    left.scatter(torque[~converged], rows["random_no_rotation"][~converged], facecolors="none",
                 edgecolors="tab:blue", label="RK4, not converged at half the step")  # fmt: skip
    left.axhline(0.9, color="red", lw=0.8, ls="--")
    left.set_xlabel("servo torque limit (N m)")
    left.set_ylabel("random episodes without a full rotation")
    left.set_title("criterion 2 (feasible above the line)", fontsize=8)
    left.legend(fontsize=6)
    for share, marker, label in (("screen_rotating", "o", "rotating"),
                                 ("screen_giant_swing", "*", "giant swing")):  # fmt: skip
        values = rows[share]
        right.scatter(torque[converged], values[converged], marker=marker, color="tab:green",
                      label=f"{label} (converged)")  # fmt: skip
        right.scatter(torque[~converged], values[~converged], marker=marker, facecolors="none",
                      edgecolors="tab:green", label=f"{label} (not converged)")  # fmt: skip
    if passed.any():
        right.scatter(torque[passed], rows["screen_giant_swing"][passed], s=200,
                      facecolors="none", edgecolors="limegreen", linewidths=2)  # fmt: skip
    right.axhline(0.3, color="red", lw=0.8, ls="--")
    right.set_ylim(-0.02, 1.0)
    right.set_xlabel("servo torque limit (N m)")
    right.set_ylabel("share of the last 10 of 60 episodes")
    right.set_title("learning screen, epsilon-greedy Q-learning (feasible above the line)",
                    fontsize=8)  # fmt: skip
    right.legend(fontsize=6)
    if tuned:
        criterion_5_panel(axes[2], rows, min_wilson_low)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=130)
    plt.close(fig)


def criterion_5_panel(ax, rows, min_wilson_low: float) -> None:
    """Draw the fifth pass's criterion 5 per candidate: the pooled giant_swing_at_end with
    its Wilson 95% CI, each seed's fraction, the criterion's threshold and the pick's bound
    (green: what ``pick`` accepts)."""
    done = rows[rows["giant_swing_at_end_by_seed"].notna()].reset_index(drop=True)
    labels = []
    for i, row in done.iterrows():
        changes = {k: v for k, v in json.loads(row["changes"]).items() if k != "agent.gamma"}
        agent = json.loads(row["tuned_agent"])
        labels.append(
            (", ".join(f"{k.replace('servo_torque_limit', 'torque')} {v}"
                       for k, v in changes.items()) or "default")
            + f"\n(eps {agent['epsilon']}, alpha {agent['alpha']})"
        )  # fmt: skip
        n = int(row["learn_trials"])
        point = float(row["giant_swing_at_end"])
        low, high = wilson(int(round(point * n)), n)
        good = str(row["passed"]) == "True" and low >= min_wilson_low
        ax.errorbar(i, point, yerr=[[point - low], [high - point]], fmt="o", capsize=4,
                    color="tab:green" if good else "tab:grey")  # fmt: skip
        for value in json.loads(row["giant_swing_at_end_by_seed"]):
            ax.scatter(i + 0.15, value, marker="_", s=80, color="black")
    threshold = calibrate.LEARNED_AT_END
    ax.axhline(threshold, color="red", lw=0.8, ls="--", label=f"criterion 5: {threshold:g}")
    if min_wilson_low > 0:
        ax.axhline(min_wilson_low, color="orange", lw=0.8, ls=":",
                   label=f"pick: Wilson low >= {min_wilson_low:g}")  # fmt: skip
    ax.set_xticks(range(len(labels)), labels, fontsize=6)
    ax.set_ylim(0, 1)
    ax.set_ylabel("giant_swing_at_end (pooled; dashes: each seed)")
    ax.set_title("criterion 5 with each domain's own tuned agent (green: passes the pick)",
                 fontsize=8)  # fmt: skip
    ax.legend(fontsize=6, loc="lower right")


def main(argv=None) -> None:
    """Command line (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", required=True, help="the search's JSON spec")
    parser.add_argument("--out", required=True, help="CSV, one row per candidate (appended)")
    parser.add_argument("--screen-episodes", type=int, default=60)
    parser.add_argument("--screen-trials", type=int, default=16)
    parser.add_argument(
        "--learn-trials", type=int, default=20, help="criterion 5's trials (fourth pass: 50)"
    )
    parser.add_argument(
        "--plot", help="only draw the CSV's feasible-region figure to this PNG, print its table"
    )
    parser.add_argument("--first-pass", help="with --plot: an earlier search's CSV, in grey")
    parser.add_argument(
        "--shard", default="0/1", help="K/N: only the candidates whose index is K modulo N"
    )
    args = parser.parse_args(argv)
    if args.plot:
        spec = json.loads(Path(args.spec).read_text())
        low = spec.get("pick", {}).get("min_wilson_low", 0.0)
        first = args.first_pass and Path(args.first_pass)
        plot(Path(args.out), Path(args.plot), first, spec.get("base", {}), low)
        print(markdown(Path(args.out)))
        return
    spec = json.loads(Path(args.spec).read_text())
    try:
        candidates(spec)
        k, n = (int(x) for x in args.shard.split("/"))
        if not 0 <= k < n:
            raise ValueError
    except ConfigError as error:
        parser.error(str(error))
    except ValueError:
        parser.error(f"--shard {args.shard!r} is not K/N with 0 <= K < N")
    rows = run(
        spec,
        Path(args.out),
        log=lambda line: print(line, flush=True),
        screen_episodes=args.screen_episodes,
        screen_trials=args.screen_trials,
        learn_trials=args.learn_trials,
        shard=(k, n),
    )
    best = pick(rows, spec.get("pick", {}).get("min_wilson_low", 0.0))
    print("picked:" if n == 1 else f"picked among shard {k}/{n}'s rows only:", best)


if __name__ == "__main__":
    main()
