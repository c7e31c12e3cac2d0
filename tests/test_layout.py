"""The package layout of lsq: its import graph has no cycle and every import goes down the layers.

The graph is read from the source with ``ast``: every ``import`` and ``from ... import`` at
any depth (an import inside a function runs whenever the function does, so it counts as
much as one at the top), relative imports resolved.  ``from pkg import name`` is an edge
to the module ``pkg.name`` where that is a module, else to ``pkg`` itself.

The layers (``LAYERS``, lowest first), each a folder of the package: a module may import
its own layer and the layers below it, never one above; in a layer of peers (the domains;
the learners) one package does not import another.

- low level, the modules in the package root and nothing else (``ROOT_MODULES``): the
  lockstep engine, seeding, validation, the episode protocol (and its config fields), the
  LS model, the episode metrics, what the domains' discretisers and engine adapters share
  (``lsq.tabular``), the task registry and the small helpers;
- domains: ``lsq.swing``, ``lsq.acrobot`` and every package of ``lsq.engine.DOMAINS``:
  model, task, discretiser, engine adapter, metrics, reference controller;
- learners: ``lsq.td`` (the tabular TD agents and their loop) and ``lsq.bandits``;
- ``lsq.analysis``: what is concluded (statistics, power, robustness, claims, summary);
- ``lsq.run``: what is simulated (config, plan, trials, tables, tuning, trajectories);
  above the analysis, since the plan checks the judges a config names and the tuning
  selects by the statistics;
- ``lsq.report.html``: what is shown (figures, the HTML report);
- tools: ``lsq.studies`` (the calibrations and the agents' checks) and ``lsq.bench``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from lsq.engine import DOMAINS

PACKAGE = Path(__file__).resolve().parents[1] / "lsq"
# The low level is the package root: every module directly in lsq/ (a module the pipeline
# layers import belongs in their folder, not beside these).
ROOT_MODULES = tuple(
    "lsq" if p.stem == "__init__" else f"lsq.{p.stem}" for p in sorted(PACKAGE.glob("*.py"))
)
# (name, peers: whether its packages may not import each other, its modules or packages)
LAYERS = (
    ("low level", False, ROOT_MODULES),
    (
        "domains",
        True,
        tuple(
            dict.fromkeys(
                ["lsq.swing", "lsq.acrobot"]
                + [module.rsplit(".", 1)[0] for module in DOMAINS.values()]
            )
        ),
    ),
    ("learners", True, ("lsq.td", "lsq.bandits")),
    ("analysis", False, ("lsq.analysis",)),
    ("run", False, ("lsq.run",)),
    ("report", False, ("lsq.report",)),
    ("tools", False, ("lsq.studies", "lsq.bench")),
)


def module_name(path: Path, root: Path = PACKAGE) -> str:
    """Return the dotted name of the module at ``path`` (a package: its __init__.py)."""
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_of(source: str, module: str, is_package: bool, known: set[str]) -> set[str]:
    """Return the lsq modules that ``source`` (module ``module``) imports, at any depth.

    ``known``: every module of the package, to tell ``from pkg import submodule`` from
    ``from pkg import name``.
    """
    package = module if is_package else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                out.add(sub if sub in known else target)
    return {name for name in out if name == "lsq" or name.startswith("lsq.")}


def import_graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    """Return {module: the lsq modules it imports} for every module under ``root``."""
    paths = {module_name(p, root): p for p in sorted(root.rglob("*.py"))}
    known = set(paths)
    return {
        name: imports_of(path.read_text(), name, path.name == "__init__.py", known) - {name}
        for name, path in paths.items()
    }


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """Return one import cycle of ``graph`` as [a, b, ..., a], or None if it has none."""
    state: dict[str, int] = {}  # 1: on the current path, 2: finished
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (cycle := visit(nxt)) is not None:
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)) is not None:
            return cycle
    return None


def place(module: str, layers=LAYERS) -> tuple[int, str, bool] | None:
    """Return (layer index, the entry it falls under, peers) of ``module`` by its longest
    matching entry (a module, or a package and everything in it; ``lsq`` itself is only
    the package's __init__); None if unplaced."""
    best = None
    for rank, (_, peers, entries) in enumerate(layers):
        for entry in entries:
            inside = entry != "lsq" and module.startswith(entry + ".")
            if (module == entry or inside) and (best is None or len(entry) > len(best[1])):
                best = (rank, entry, peers)
    return best


def layer_violations(graph: dict[str, set[str]], layers=LAYERS) -> list[str]:
    """Return every import of ``graph`` that breaks ``layers`` (or whose module has no
    layer), as readable lines."""
    problems = []
    for module in sorted(graph):
        here = place(module, layers)
        if here is None:
            problems.append(f"{module} is in no layer (add it to LAYERS)")
            continue
        for target in sorted(graph[module]):
            there = place(target, layers)
            if there is None:
                problems.append(f"{module} imports {target}, which is in no layer")
            elif there[0] > here[0]:
                problems.append(
                    f"{module} ({layers[here[0]][0]}) imports {target} ({layers[there[0]][0]})"
                )
            elif there[0] == here[0] and here[2] and there[1] != here[1]:
                problems.append(
                    f"{module} imports {target}: {here[1]} and {there[1]} are peers "
                    f"({layers[here[0]][0]})"
                )
    return problems


# -- the package itself -------------------------------------------------------------------


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    return import_graph()


def test_the_package_has_no_import_cycle(graph):
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_every_import_goes_down_the_layers(graph):
    problems = layer_violations(graph)
    assert not problems, "\n".join(problems)


def test_the_graph_sees_the_studies_and_their_imports(graph):
    """The graph is the real one: the studies are found and their (partly function-local)
    imports of the domains and of lsq.td are edges."""
    assert "lsq.swing.engine" in graph["lsq.studies.swing_calibration"]
    assert "lsq.td.learn" in graph["lsq.studies.swing_calibration"]  # inside learnability
    assert "lsq.td.learn" in graph["lsq.studies.acrobot_calibration"]
    assert "lsq.studies.common" in graph["lsq.studies.swing_search"]
    assert place("lsq.metrics")[1] == "lsq.metrics"
    assert place("lsq.metrics")[0] == 0
    assert {"lsq.acrobot_v1", "lsq.cartpole", "lsq.gym_task", "lsq.dm_suite"} <= set(LAYERS[1][2])
    # the generic suite task imports only the low-level modules (and itself)
    assert {m.split(".")[1] for m in graph["lsq.dm_suite.engine"]} <= {
        "engine", "metrics", "validation", "tabular", "dm_suite",
    }  # fmt: skip
    # the layers are the folders: each pipeline module sits in its layer's folder
    assert place("lsq.run.plan")[1] == "lsq.run" and place("lsq.report.html")[1] == "lsq.report"
    assert "lsq.analysis.stats" in graph["lsq.run.plan"]


# -- the checker, on small graphs with planted faults --------------------------------------


def test_imports_are_read_at_any_depth_and_relative_ones_resolved():
    source = (
        "import os\n"
        "from lsq import seeding\n"
        "from lsq.swing import GiantSwingTaskConfig\n"
        "def f():\n"
        "    if True:\n"
        "        from lsq.td.learn import run_chunk\n"
        "    from . import domain\n"
        "    from .config import X\n"
        "    import lsq.run.plan\n"
    )
    known = {"lsq", "lsq.seeding", "lsq.swing", "lsq.swing.domain", "lsq.swing.config",
             "lsq.td.learn", "lsq.run.plan"}  # fmt: skip
    found = imports_of(source, "lsq.swing.engine", False, known)
    assert found == {
        "lsq.seeding", "lsq.swing", "lsq.td.learn", "lsq.swing.domain", "lsq.swing.config",
        "lsq.run.plan",
    }  # fmt: skip
    assert imports_of("from . import engine\n", "lsq.swing", True, {"lsq.swing.engine"}) == {
        "lsq.swing.engine"
    }


def test_a_planted_cycle_is_found_and_named():
    graph = {"lsq.a": {"lsq.b"}, "lsq.b": {"lsq.c"}, "lsq.c": {"lsq.a"}, "lsq.d": {"lsq.a"}}
    assert find_cycle(graph) == ["lsq.a", "lsq.b", "lsq.c", "lsq.a"]
    assert find_cycle({"lsq.a": {"lsq.b"}, "lsq.b": set(), "lsq.c": {"lsq.a", "lsq.b"}}) is None
    # a function-local import closes a cycle as much as a top-level one
    local = "def f():\n    from lsq.swing import search\n"
    known = {"lsq.swing.search", "lsq.swing.calibrate"}
    edges = {
        "lsq.swing.calibrate": imports_of(local, "lsq.swing.calibrate", False, known),
        "lsq.swing.search": {"lsq.swing.calibrate"},
    }
    assert find_cycle(edges) == ["lsq.swing.calibrate", "lsq.swing.search", "lsq.swing.calibrate"]


@pytest.mark.parametrize(
    ("module", "target", "message"),
    [
        ("lsq.swing.search", "lsq.td.learn", "(domains) imports lsq.td.learn (learners)"),
        ("lsq.acrobot.calibrate", "lsq.td", "(domains) imports lsq.td (learners)"),
        ("lsq.td.sanity", "lsq.run.plan", "(learners) imports lsq.run.plan (run)"),
        ("lsq.td.learn", "lsq.studies.common", "imports lsq.studies.common (tools)"),
        (
            "lsq.swing.engine",
            "lsq.analysis.stats",
            "(domains) imports lsq.analysis.stats (analysis)",
        ),
        ("lsq.analysis.claims", "lsq.run.plan", "(analysis) imports lsq.run.plan (run)"),
        ("lsq.run.plan", "lsq.report.html", "(run) imports lsq.report.html (report)"),
        ("lsq.report.html", "lsq.bench.swing", "(report) imports lsq.bench.swing (tools)"),
        ("lsq.acrobot.engine", "lsq.swing.metrics", "lsq.acrobot and lsq.swing are peers"),
        ("lsq.cartpole.engine", "lsq.acrobot_v1.domain", "are peers"),
        ("lsq.engine", "lsq.swing.engine", "(low level) imports lsq.swing.engine (domains)"),
        ("lsq.unplaced", "lsq.seeding", "lsq.unplaced is in no layer"),
    ],
)
def test_a_planted_violation_is_reported(module, target, message):
    clean = {
        "lsq.seeding": set(),
        "lsq.swing.engine": {"lsq.engine", "lsq.swing.metrics"},
        "lsq.acrobot.engine": {"lsq.engine", "lsq.metrics"},
        "lsq.td.learn": {"lsq.swing.engine", "lsq.acrobot.engine", "lsq.seeding"},
        "lsq.studies.swing_search": {"lsq.td.learn", "lsq.analysis.stats", "lsq.studies.common"},
        "lsq.run.plan": {"lsq.analysis.claims", "lsq.run.config"},
    }
    assert layer_violations(clean) == []
    planted = {**clean, module: clean.get(module, set()) | {target}}
    problems = layer_violations(planted)
    assert len(problems) == 1 and message in problems[0], problems
