"""The repository's imports run one way: no import cycle anywhere (lazy imports inside functions
included), and agents/ in layers that import only downward (agents/__init__.py's list):

    bentknee_gym  <-  agents.paths, agents.evaluation  <-  agents.controllers
                  <-  agents.learning  <-  agents' commands (benchmark, reports, video, ...)  <-  train.py

The graph is read from the source with ast, so a module that is never imported by the tests is
checked too; every module is then imported, so a moved name fails here and not in a user's hands.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("bentknee_gym", "agents")
SCRIPTS = ("train.py",)


def modules(root: Path) -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in sorted((root / pkg).rglob("*.py")):
            parts = list(p.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = p
    for s in SCRIPTS:
        if (root / s).is_file():
            out[Path(s).stem] = root / s
    return out


def import_graph(root: Path) -> dict[str, set[str]]:
    """module -> the repository's modules it imports (a name imported from a package counts as
    its submodule when there is one)."""
    mods = modules(root)

    def resolve(name: str):
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, set[str]] = {m: set() for m in mods}
    for m, p in mods.items():
        package = m if p.name == "__init__.py" else m.rpartition(".")[0]
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")
                    parts = parts[:len(parts) - (node.level - 1)]
                    base = ".".join(parts + ([base] if base else []))
                targets = [f"{base}.{a.name}" for a in node.names] + [base]
            else:
                continue
            for t in targets:
                r = resolve(t)
                if r and r != m:
                    graph[m].add(r)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out = []
    counter = 0
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


def layer(module: str) -> int:
    """The layer of a module: the lower may never import the higher."""
    if module.startswith("bentknee_gym"):
        return 0
    if module in ("agents", "agents.paths") or module.startswith("agents.evaluation"):
        return 1
    if module.startswith("agents.controllers"):
        return 2
    if module.startswith("agents.learning"):
        return 3
    if module.startswith("agents"):
        return 4
    return 5  # train.py


def test_no_import_cycle():
    found = cycles(import_graph(ROOT))
    assert not found, f"import cycles: {found}"


def test_agents_import_only_downward():
    up = [(m, t) for m, ts in import_graph(ROOT).items() for t in ts
          if layer(t) > layer(m) and t != "agents"]
    assert not up, "imports that point up a layer: " + ", ".join(f"{m} -> {t}" for m, t in up)


def test_the_checks_fail_on_a_planted_cycle_and_an_upward_import(tmp_path):
    for pkg in PACKAGES:
        (tmp_path / pkg).mkdir()
        (tmp_path / pkg / "__init__.py").write_text("")
    (tmp_path / "agents" / "evaluation").mkdir()
    (tmp_path / "agents" / "evaluation" / "__init__.py").write_text("")
    # evaluation -> benchmark (lazily, inside a function: still an edge) -> evaluation
    (tmp_path / "agents" / "evaluation" / "episodes.py").write_text(
        "def f():\n    from agents.benchmark import run\n")
    (tmp_path / "agents" / "benchmark.py").write_text("from .evaluation import episodes\n")
    g = import_graph(tmp_path)
    assert g["agents.evaluation.episodes"] == {"agents.benchmark"}
    assert cycles(g) == [["agents.benchmark", "agents.evaluation.episodes"]]
    assert layer("agents.benchmark") > layer("agents.evaluation.episodes")


@pytest.mark.parametrize("module", sorted(m for m in modules(ROOT)
                                          if m not in {Path(s).stem for s in SCRIPTS}
                                          and not m.endswith("__main__")))
def test_every_module_imports(module):
    if module.startswith(("agents.learning", "agents.benchmark", "agents.video",
                          "agents.gain_schedule_figure", "agents.reports")):
        pytest.importorskip("stable_baselines3")
    importlib.import_module(module)


def test_the_version_is_written_once():
    """bentknee_gym.__version__ is the installed distribution's, from pyproject.toml."""
    import tomllib

    import bentknee_gym

    with open(ROOT / "pyproject.toml", "rb") as f:
        assert bentknee_gym.__version__ == tomllib.load(f)["project"]["version"]
    assert "0.1.0" not in (ROOT / "bentknee_gym" / "__init__.py").read_text()
