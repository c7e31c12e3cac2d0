"""One colour per condition, the same in every figure, from a colour-blind-safe palette.

The palette is Okabe and Ito's (2008), safe for the common colour-vision deficiencies.
The conditions the claims compare get the strongest colours: every claim's (and every
experiment's) target vermillion, each claim's first baseline blue, its further baselines
bluish green; the other conditions take the remaining colours in the order the config
lists them, never one that another condition of the same experiment already has.  The
assignment reads only the config, so a condition keeps its colour from one figure, and
one experiment, to the next.  No heavy imports: the Snakefile calls this to hand each
figure job its experiment's colours.
"""

from __future__ import annotations

TARGET = "#D55E00"  # vermillion
BASELINE = "#0072B2"  # blue
SECOND_BASELINE = "#009E73"  # bluish green
OTHERS = (
    "#E69F00",  # orange
    "#CC79A7",  # reddish purple
    "#56B4E9",  # sky blue
    "#7F7F7F",  # grey
    "#000000",  # black
    "#B8A200",  # a darker yellow than Okabe-Ito's #F0E442, readable on white
)
STRONG = (TARGET, BASELINE)


def condition_colours(config: dict) -> dict[str, str]:
    """Return {condition: hex colour} for every condition of every experiment in ``config``."""
    colours: dict[str, str] = {}
    claims = (config.get("claims") or {}).values()
    for claim in claims:
        if claim.get("target") and not _clashes(config, colours, claim["target"], TARGET):
            colours.setdefault(claim["target"], TARGET)
    for experiment in config.get("experiments", {}).values():
        target = experiment.get("target")
        for name in [target] if isinstance(target, str) else target or []:
            if not _clashes(config, colours, name, TARGET):
                colours.setdefault(name, TARGET)
    for claim in claims:
        baselines = claim.get("baselines") or ([claim["baseline"]] if claim.get("baseline") else [])
        for rank, baseline in enumerate(baselines):
            strong = BASELINE if rank == 0 else SECOND_BASELINE
            if not _clashes(config, colours, baseline, strong):
                colours.setdefault(baseline, strong)
    for experiment in config.get("experiments", {}).values():
        names = list(experiment.get("conditions", {}))
        taken = {colours[n] for n in names if n in colours}
        for name in names:
            if name in colours:
                continue
            free = [c for c in (SECOND_BASELINE, *OTHERS) if c not in taken]
            colours[name] = free[0] if free else OTHERS[len(taken) % len(OTHERS)]
            taken.add(colours[name])
    return colours


def _clashes(config: dict, colours: dict[str, str], name: str, colour: str) -> bool:
    """Return whether another condition of an experiment that runs ``name`` already has
    ``colour`` (a second claim's target or baseline in the same experiment, e.g. the tuned
    ones beside the defaults: they take the next free colour instead)."""
    for experiment in config.get("experiments", {}).values():
        names = experiment.get("conditions", {})
        if name in names and any(colours.get(o) == colour for o in names if o != name):
            return True
    return False


def experiment_colours(config: dict, experiment: str) -> dict[str, str]:
    """Return the colours of ``experiment``'s conditions (what its figure job needs)."""
    colours = condition_colours(config)
    return {c: colours[c] for c in config["experiments"][experiment].get("conditions", {})}
