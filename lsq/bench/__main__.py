"""``python -m lsq.bench <benchmark> [--json FILE]``: run one speed benchmark (BENCHMARKS)."""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

# Subcommand -> module exposing add_arguments(parser) and measure(args) -> dict.
# Imported lazily, so one benchmark works while another's dependencies are missing.
BENCHMARKS = {
    "bandit": ("lsq.bench.bandit", "vectorised bandit simulation against the plain loop"),
    "swing": ("lsq.bench.swing", "giant-swing simulation speed"),
    "acrobot": ("lsq.bench.acrobot", "dm_control acrobot simulation speed"),
    "cartpole": ("lsq.bench.cartpole", "dm_control cartpole swing-up simulation speed"),
    "acrobot_v1": ("lsq.bench.acrobot_v1", "Acrobot-v1 engine against gymnasium's env.step"),
    "gymnasium": (
        "lsq.bench.gymnasium",
        "task=gymnasium's engine against gymnasium's own vector env stepped alone",
    ),
    "dm_suite": ("lsq.bench.dm_suite", "task=dm_suite against the suite's env.step, side by side"),
    "stacking": ("lsq.bench.stacking", "conditions of other options: separate against stacked"),
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="python -m lsq.bench", description=__doc__)
    parser.add_argument("benchmark", choices=sorted(BENCHMARKS))
    name = parser.parse_known_args(argv)[0].benchmark
    module_name, help_text = BENCHMARKS[name]
    module = importlib.import_module(module_name)

    parser = argparse.ArgumentParser(prog=f"python -m lsq.bench {name}", description=help_text)
    parser.add_argument("--json", type=Path, help="write the result to this JSON file")
    module.add_arguments(parser)
    args = parser.parse_args(argv[1:])
    result = module.measure(args)
    text = json.dumps(result, indent=2)
    print(text)
    if args.json is not None:
        from lsq.io import write_text

        write_text(args.json, text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
