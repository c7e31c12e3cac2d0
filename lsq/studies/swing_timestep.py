"""Physics-timestep study: the domain's statistics at 2.5 to 20 ms (implicitfast)
and with RK4 at the largest step where it is stable, each against the finest step's.

    python -m lsq.studies.swing_timestep --json docs/data/giant_swing_timestep.json \
        [--overrides JSON]

Per step: criterion 1 (random actions, ``stability_seeds`` x 10,000 control steps: no
divergence, max energy), criterion 2 (100 trials x 2 random episodes: fraction with no
full rotation, Wilson 95% CI; the distribution of the maximum swing amplitude: quartiles,
bootstrap CI of the median, two-sample Kolmogorov-Smirnov test against the finest step),
criterion 3 (the reference controller's time to its first rotation, rotations in 30 s;
and its spread: the median first rotation from 200 perturbed starts, bootstrap CI), and a
short learning run (epsilon-greedy Q-learning, lsq.td, ``q_trials`` x
``q_episodes``: mean reward and giant-swing fraction of the last 10% of episodes, bootstrap
CI over trials), with the wall time of each part.  Random streams are the same at
every step (the same seeds), so differences are the integrator's.

Agreement with the finest step (``agrees``): the CIs of the no-rotation fraction, of the
median amplitude and of the learning run's final reward overlap the finest step's, the
KS test does not reject at 5%, and the controller's first rotation is within 10% of the
finest step's (or it rotates at neither).  The study picks the largest implicitfast step
that agrees (``--configs``: the largest of the given configurations that agrees).

Two later rules (the third study, docs/giant_swing.md, says why and what each picks):
``agrees_ci`` replaces the single-trajectory controller check, which has no CI and which a
chaotic swing fails under any change of step, by the overlap of the controller spread's
CIs (``chosen_ci``); ``agrees_test`` asks more than overlapping CIs: stable, KS not
rejecting, and every statistic with a CI (no-rotation fraction, median amplitude, the
spread's median, final reward) within z 1.96 of the finest step's, its standard error
from the CIs' widths (``chosen_test``: the default domain's step).
    python -m lsq.studies.swing_timestep --json F --add-spread   # adds both to an older study
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy import stats as scipy_stats

from lsq import seeding
from lsq.metrics import EpisodeAccumulator
from lsq.studies import swing_calibration as calibrate
from lsq.studies.common import plain, random_episodes, wilson
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.controller import REFERENCE_TABLES, PumpingController
from lsq.swing.engine import LockstepEngine, SimulationDiverged

# the 2.5, 5, 10, 20 ms and, because implicitfast diverges at 10 ms, 6.25 and 8.33
# ms (16 and 12 substeps of the 0.1-s control period)
STEPS = (0.0025, 0.005, 0.1 / 16, 0.1 / 12, 0.01, 0.02)
STUDY_SEED = 20121202  # not an experiment's seed (config/config.yaml: 2013xxxx)


def bootstrap_ci(values, statistic=np.mean, samples: int = 2000, seed: int = 0):
    """Return the percentile-bootstrap 95% CI of ``statistic`` of ``values``."""
    values = np.asarray(values, dtype=float)
    rng = np.random.default_rng(seed)
    draws = rng.integers(len(values), size=(samples, len(values)))
    boot = np.apply_along_axis(statistic, 1, values[draws])
    low, high = np.quantile(boot, [0.025, 0.975])
    return (float(low), float(high))


def controller_spread(
    cfg: GiantSwingTaskConfig,
    postures,
    *,
    trials: int = 200,
    prefix_steps: int = 20,
    seconds: float = 30.0,
    seed: int = STUDY_SEED,
) -> dict:
    """Return the reference controller's first rotation from ``trials`` perturbed starts:
    from rest, a uniformly drawn number (0 to ``prefix_steps``) of uniformly random actions,
    then the controller (``postures``) until ``seconds``.  The median first-rotation time
    (s from the start, censored at ``seconds`` where a start never rotates) with its
    bootstrap 95% CI: a statistic with a CI, where ``controller_check``'s single deterministic
    trajectory has none (a chaotic swing can shift its first rotation by a swing cycle under
    any change of step; docs/giant_swing.md)."""
    rng = seeding.stream(seeding.trial_seeds(seed, 0, 1)[0], seeding.EVALUATION)
    prefix = rng.integers(prefix_steps + 1, size=trials)
    steps = round(seconds / cfg.control_period)
    controller = PumpingController(cfg, postures)
    first = np.full(trials, np.inf)
    with LockstepEngine(cfg, trials) as engine:
        engine.reset()
        acc = EpisodeAccumulator(trials, engine.n_actions, window=2, max_period=1)
        angle, velocity = np.zeros(trials), np.zeros(trials)
        for t in range(steps):
            actions = controller.act(angle, velocity)
            random = t < prefix
            actions[random] = rng.integers(engine.n_actions, size=int(random.sum()))
            out = engine.step(actions)
            acc.update(out.states, actions, out.rewards, out.bar_angle)
            angle, velocity = out.bar_angle.copy(), out.bar_velocity.copy()
            newly = (acc.result().rotations > 0) & np.isinf(first)
            first[newly] = (t + 1) * cfg.control_period
    censored = np.minimum(first, seconds)
    return {
        "trials": trials,
        "prefix_steps": prefix_steps,
        "rotated_fraction": float(np.isfinite(first).mean()),
        "first_rotation_median_s": float(np.median(censored)),
        "first_rotation_median_ci_s": bootstrap_ci(censored, np.median),
        "first_rotation_quartiles_s": np.quantile(censored, [0.25, 0.75]).tolist(),
    }


def measure(
    cfg: GiantSwingTaskConfig,
    *,
    stability_seeds: int = 20,
    random_trials: int = 100,
    q_trials: int = 20,
    q_episodes: int = 40,
    seed: int = STUDY_SEED,
) -> dict:
    """Return one step's statistics (module docstring), with the raw amplitudes."""
    out: dict = {"timestep": cfg.timestep, "integrator": cfg.integrator}
    start = time.perf_counter()
    out["stability"] = calibrate.check_stability(cfg, trials=stability_seeds, seed=seed, threads=1)
    start = time.perf_counter()
    rotated, amplitude = random_episodes(cfg, trials=random_trials, episodes=2, seed=seed)
    wall = time.perf_counter() - start
    n = len(rotated)
    out["random"] = {
        "episodes": n,
        "no_rotation_fraction": float(1 - rotated.mean()),
        "no_rotation_ci": wilson(int(n - rotated.sum()), n),
        "amplitude_quartiles_deg": np.quantile(amplitude, [0.25, 0.5, 0.75]).tolist(),
        "amplitude_median_ci_deg": bootstrap_ci(amplitude, np.median),
        "wall_s": wall,
        "us_per_trial_step": 1e6 * wall / (n * cfg.episode_steps),
    }
    out["_amplitude"] = amplitude
    out["controller"] = calibrate.controller_check(cfg)
    out["controller_spread"] = controller_spread(
        cfg, REFERENCE_TABLES[out["controller"]["table"]], seed=seed
    )
    learn = calibrate.learnability(
        cfg, trials=q_trials, episodes=q_episodes, episode_steps=cfg.episode_steps, seed=seed
    )
    rewards = np.asarray(learn.pop("final_reward_per_trial"))
    out["learning"] = {
        "trials": q_trials,
        "episodes": q_episodes,
        "final_reward": float(rewards.mean()),
        "final_reward_ci": bootstrap_ci(rewards),
        "rotating_episodes_at_end": learn["rotating_episodes_at_end"],
        "giant_swing_episodes_at_end": learn["giant_swing_episodes_at_end"],
        "wall_s": learn["wall_s"],
        "us_per_trial_step": 1e6 * learn["wall_s"] / (q_trials * q_episodes * cfg.episode_steps),
    }
    return out


def _overlap(a, b) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


def agreement(row: dict, finest: dict) -> dict:
    """Return which of the statistics of ``row`` agree with ``finest``'s (module docstring)."""
    ks = scipy_stats.ks_2samp(row["_amplitude"], finest["_amplitude"])
    first, first_ref = (
        row["controller"]["first_rotation_s"],
        finest["controller"]["first_rotation_s"],
    )
    checks = {
        "stable": row["stability"]["diverged"] is None,
        "no_rotation": _overlap(
            row["random"]["no_rotation_ci"], finest["random"]["no_rotation_ci"]
        ),
        "amplitude_median": _overlap(
            row["random"]["amplitude_median_ci_deg"], finest["random"]["amplitude_median_ci_deg"]
        ),
        "amplitude_ks": bool(ks.pvalue > 0.05),
        "controller": (first is None and first_ref is None)
        or (
            first is not None
            and first_ref is not None
            and abs(first - first_ref) <= 0.1 * first_ref
        ),
        "learning": _overlap(
            row["learning"]["final_reward_ci"], finest["learning"]["final_reward_ci"]
        ),
    }
    out = {"ks_pvalue": float(ks.pvalue), **checks, "agrees": all(checks.values())}
    return {**out, **spread_agreement(row, finest, checks)}


def spread_agreement(row: dict, finest: dict, checks: dict) -> dict:
    """Return the CI rule's agreement (``agrees_ci``): every check of ``checks`` but the
    single-trajectory ``controller``, which the spread's CI overlap replaces (empty where
    either row has no ``controller_spread``)."""
    if "controller_spread" not in row or "controller_spread" not in finest:
        return {}
    spread = _overlap(
        row["controller_spread"]["first_rotation_median_ci_s"],
        finest["controller_spread"]["first_rotation_median_ci_s"],
    )
    others = {k: v for k, v in checks.items() if k != "controller"}
    tests = difference_tests(row, finest)
    return {
        "controller_spread": spread,
        "agrees_ci": spread and all(others.values()),
        "difference_z": tests,
        "agrees_test": bool(
            checks["stable"] and checks["amplitude_ks"] and max(tests.values()) <= Z_95
        ),
    }


Z_95 = 1.959964


def _z(estimate, ci, estimate_ref, ci_ref) -> float:
    """Return |estimate - estimate_ref| over the normal-approximation standard error of the
    difference, each standard error taken from its 95% CI's width (0 where both are 0)."""
    se = np.hypot((ci[1] - ci[0]) / (2 * Z_95), (ci_ref[1] - ci_ref[0]) / (2 * Z_95))
    diff = abs(estimate - estimate_ref)
    if se == 0:
        return 0.0 if diff == 0 else float("inf")
    return float(diff / se)


def difference_tests(row: dict, finest: dict) -> dict:
    """Return, per statistic with a CI, the z of its difference from ``finest``'s: the test
    rule (``agrees_test``) asks every one to stay within 1.96 (no difference at 5%), where
    the CI rule only asks the two 95% CIs to overlap (which they can do with a difference
    significant at about 0.6%)."""
    pairs = {
        "no_rotation": ("random", "no_rotation_fraction", "no_rotation_ci"),
        "amplitude_median": ("random", None, "amplitude_median_ci_deg"),
        "controller_spread": (
            "controller_spread",
            "first_rotation_median_s",
            "first_rotation_median_ci_s",
        ),
        "learning": ("learning", "final_reward", "final_reward_ci"),
    }
    out = {}
    for name, (part, key, ci) in pairs.items():
        a, b = row[part], finest[part]
        if key is None:  # the amplitude's median is the middle quartile
            est, est_ref = a["amplitude_quartiles_deg"][1], b["amplitude_quartiles_deg"][1]
        else:
            est, est_ref = a[key], b[key]
        out[name] = _z(est, a[ci], est_ref, b[ci])
    return out


def stable_rk4_step(cfg: GiantSwingTaskConfig, steps=STEPS) -> float | None:
    """Return the largest of ``steps`` at which RK4 survives a short random-action check."""
    for step in sorted(steps, reverse=True):
        try:
            result = calibrate.check_stability(
                replace(cfg, timestep=step, integrator="RK4"), trials=4, steps=2000, threads=1
            )
        except SimulationDiverged:
            continue
        if result["diverged"] is None:
            return step
    return None


def study(cfg: GiantSwingTaskConfig, *, steps=STEPS, configs=None, log=print, **sizes) -> dict:
    """Return every step's statistics, their agreement with the first (the finest
    implicitfast step, or ``configs[0]``) and the chosen step.

    ``configs``: (timestep, integrator) pairs to compare instead of implicitfast at
    ``steps`` and RK4 at its largest stable step, the first of them the reference.
    """
    rows = []
    rk4 = None
    if configs:
        for step, integrator in configs:
            rows.append(_measured(replace(cfg, timestep=step, integrator=integrator), sizes))
            log(_brief(rows[-1]))
    else:
        for step in sorted(steps):
            rows.append(_measured(replace(cfg, timestep=step, integrator="implicitfast"), sizes))
            log(_brief(rows[-1]))
        rk4 = stable_rk4_step(cfg, steps)
        if rk4 is not None:
            rows.append(_measured(replace(cfg, timestep=rk4, integrator="RK4"), sizes))
            log(_brief(rows[-1]))
    finest = rows[0]
    for row in rows:
        if "diverged" in row:
            row["agreement"] = {"stable": False, "agrees": False}
            row["_amplitude"] = None
        else:
            row["agreement"] = agreement(row, finest)
    # the largest agreeing step (implicitfast only, unless ``configs`` names the candidates)
    agreeing = agreeing_by(rows, configs, "agrees")
    for row in rows:
        row.pop("_amplitude")
    return {
        "rows": rows,
        "chosen": _largest(agreeing),
        "chosen_ci": _largest(agreeing_by(rows, configs)),
        "chosen_test": _largest(agreeing_by(rows, configs, "agrees_test")),
        "rk4_stable_step": rk4,
    }


def agreeing_by(rows: list, configs=None, rule: str = "agrees_ci") -> list:
    """Return the rows that agree by ``rule`` (``agrees``: the declared one; ``agrees_ci``,
    ``agrees_test``: ``spread_agreement``'s), implicitfast only unless ``configs``."""
    return [
        r
        for r in rows
        if r["agreement"].get(rule) and (configs or r["integrator"] == "implicitfast")
    ]


def _largest(rows: list) -> dict | None:
    """Return the largest step (and its integrator) of ``rows``, None if there is none."""
    if not rows:
        return None
    best = max(rows, key=lambda r: r["timestep"])
    return {"timestep": best["timestep"], "integrator": best["integrator"]}


def _measured(cfg: GiantSwingTaskConfig, sizes: dict) -> dict:
    """Return ``measure(cfg)``, or the divergence where the integrator blew up."""
    try:
        return measure(cfg, **sizes)
    except SimulationDiverged as error:
        return {"timestep": cfg.timestep, "integrator": cfg.integrator, "diverged": str(error)}


def _brief(row: dict) -> str:
    if "diverged" in row:
        return f"{row['integrator']} {1000 * row['timestep']:g} ms: diverged: {row['diverged']}"
    return (
        f"{row['integrator']} {1000 * row['timestep']:g} ms: "
        f"no rotation {row['random']['no_rotation_fraction']:.3f}, "
        f"amplitude median {row['random']['amplitude_quartiles_deg'][1]:.1f} deg, "
        f"controller first rotation {row['controller']['first_rotation_s']} s, "
        f"learning final reward {row['learning']['final_reward']:.1f} "
        f"{row['learning']['final_reward_ci']}, "
        f"random {row['random']['us_per_trial_step']:.1f} us/trial-step, "
        f"learning {row['learning']['us_per_trial_step']:.1f} us/trial-step"
    )


REFERENCE = ((0.00125, "implicitfast"), (0.005, "RK4"), (0.0025, "RK4"))


def reference(cfg: GiantSwingTaskConfig, *, trials: int = 100, seed: int = STUDY_SEED) -> list:
    """Return criterion 2's statistics and the controller's at finer references than the
    study's finest step (``REFERENCE``): is 2.5 ms itself converged?"""
    rows = []
    for step, integrator in REFERENCE:
        step_cfg = replace(cfg, timestep=step, integrator=integrator)
        start = time.perf_counter()
        rotated, amplitude = random_episodes(step_cfg, trials=trials, episodes=2, seed=seed)
        wall = time.perf_counter() - start
        n = len(rotated)
        rows.append(
            {
                "timestep": step,
                "integrator": integrator,
                "no_rotation_fraction": float(1 - rotated.mean()),
                "no_rotation_ci": wilson(int(n - rotated.sum()), n),
                "amplitude_quartiles_deg": np.quantile(amplitude, [0.25, 0.5, 0.75]).tolist(),
                "amplitude_median_ci_deg": bootstrap_ci(amplitude, np.median),
                "controller": calibrate.controller_check(step_cfg),
                "random_wall_s": wall,
                "us_per_trial_step": 1e6 * wall / (n * cfg.episode_steps),
            }
        )
    return rows


def add_spread(result: dict, cfg: GiantSwingTaskConfig, *, log=print) -> dict:
    """Add ``controller_spread`` and the CI rule's agreement to a study's ``result`` (written
    before the spread existed): every stable row's spread at its step, then ``chosen_ci``."""
    check_keys = ("stable", "no_rotation", "amplitude_median", "amplitude_ks", "controller")
    rows = result["rows"]
    for row in rows:
        if "diverged" in row:
            continue
        step_cfg = replace(cfg, timestep=row["timestep"], integrator=row["integrator"])
        postures = REFERENCE_TABLES[row["controller"]["table"]]
        row["controller_spread"] = controller_spread(step_cfg, postures)
        log(f"{row['integrator']} {1000 * row['timestep']:g} ms: {row['controller_spread']}")
    finest = rows[0]
    for row in rows:
        if "diverged" not in row:
            checks = {k: row["agreement"][k] for k in (*check_keys, "learning")}
            row["agreement"].update(spread_agreement(row, finest, checks))
    configs = result.get("rk4_stable_step") is None  # a --configs study: every integrator
    result["chosen_ci"] = _largest(agreeing_by(rows, configs))
    result["chosen_test"] = _largest(agreeing_by(rows, configs, "agrees_test"))
    return result


def cost(configs, *, trials: int = 50, steps: int = 400, repeats: int = 3) -> dict:
    """Return the engine's microseconds per trial-step (one thread, random actions) of
    each (timestep, integrator) in ``configs``, interleaved ``repeats`` times (min, median):
    side by side in one process, so a shared machine's load hits them alike."""
    actions = np.random.default_rng(0).integers(9, size=(steps, trials))
    times: dict = {f"{integrator} {1000 * step:g} ms": [] for step, integrator in configs}
    for _ in range(repeats):
        for (step, integrator), name in zip(configs, times, strict=True):
            cfg = GiantSwingTaskConfig(timestep=step, integrator=integrator)
            with LockstepEngine(cfg, trials) as engine:
                engine.reset()
                start = time.perf_counter()
                for a in actions:
                    engine.step(a)
                times[name].append(1e6 * (time.perf_counter() - start) / (trials * steps))
    return {k: {"min": min(v), "median": float(np.median(v))} for k, v in times.items()}


def main(argv=None) -> None:
    """Run the study; print one line per step and write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="where to write the results (required but for --cost)")
    parser.add_argument("--overrides", help="a JSON object of GiantSwingTaskConfig fields")
    parser.add_argument("--stability-seeds", type=int, default=20)
    parser.add_argument("--q-trials", type=int, default=20)
    parser.add_argument("--q-episodes", type=int, default=40)
    parser.add_argument(
        "--reference", action="store_true", help="only the finer references (REFERENCE)"
    )
    parser.add_argument("--cost", action="store_true", help="only the engine's cost per step")
    parser.add_argument(
        "--add-spread",
        action="store_true",
        help="add the controller's spread (and chosen_ci) to the study in --json",
    )
    parser.add_argument(
        "--configs",
        help="a JSON list of [timestep, integrator] pairs, the first the reference, e.g. "
        '[[0.005, "RK4"], [0.02, "RK4"]]',
    )
    args = parser.parse_args(argv)
    cfg = GiantSwingTaskConfig(**json.loads(args.overrides or "{}"))
    if args.cost:
        print(json.dumps(cost([(0.005, "implicitfast"), (0.02, "RK4"), (0.01, "RK4")]), indent=1))
        return
    if args.add_spread:
        from lsq.io import write_text

        result = add_spread(json.loads(Path(args.json).read_text()), cfg)
        write_text(args.json, json.dumps(result, indent=2, default=plain))
        print(
            "chosen:", result["chosen"], "ci:", result["chosen_ci"], "test:", result["chosen_test"]
        )
        return
    if args.reference:
        from lsq.io import write_text

        rows = reference(cfg)
        write_text(args.json, json.dumps(rows, indent=2, default=plain))
        return
    start = time.perf_counter()
    result = study(
        cfg,
        configs=[tuple(c) for c in json.loads(args.configs)] if args.configs else None,
        log=lambda line: print(line, flush=True),
        stability_seeds=args.stability_seeds,
        q_trials=args.q_trials,
        q_episodes=args.q_episodes,
    )
    result["wall_s"] = time.perf_counter() - start
    result["config"] = {k: v for k, v in cfg.__dict__.items()}
    from lsq.io import write_text

    write_text(args.json, json.dumps(result, indent=2, default=plain))
    print("chosen:", result["chosen"], "wall", round(result["wall_s"]), "s")


if __name__ == "__main__":
    main()
