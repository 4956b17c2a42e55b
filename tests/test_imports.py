"""The architecture, checked on the source: no import cycle anywhere, slam_runner's layers point one way, and the
API reaches into slam_runner only through its maps package and its public face.

Imports are read with `ast`, wherever they stand (module level, inside a function, under TYPE_CHECKING): a cycle a
lazy import hides is still a cycle in the design."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("ga", "slam_runner", "worker", "api")

SLAM_RUNNER_LAYERS = {
    "se2": set(),
    "process": set(),
    "stopwatch": set(),
    "maps": {"se2"},
    "world": {"maps", "se2"},
    "sensors": {"world", "maps", "se2"},
    "truth": {"world", "maps", "se2"},
    "backends": {"sensors", "world", "maps", "truth", "se2", "process", "stopwatch"},
    "runs": {"backends", "sensors", "world", "maps", "truth", "se2", "process", "stopwatch"},
    "external": {"backends", "maps", "process"},
}
"""What each part of slam_runner may import besides itself: runs → backends → sensors/world/truth → maps."""


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for package in PACKAGES for p in (ROOT / package).rglob("*.py")}


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The project modules `name` imports: `from a.b import c` is a.b.c if that is a module, else a.b."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                found.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base)
    return found & known


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(modules)
    return {name: _imports(name, path, known) - {name} for name, path in modules.items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle per strongly connected component of more than one module (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, edges = work[-1]
            for nxt in edges:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph[nxt]))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        components.append(sorted(component))
    return components


def test_no_import_cycle_in_ga_slam_runner_worker_or_api():
    cycles = _cycles(_graph())
    assert not cycles, "import cycles (each a set of modules that import each other):\n" + "\n".join(
        " ↔ ".join(c) for c in cycles
    )


def test_the_cycle_finder_finds_a_cycle():
    """A check that cannot fail checks nothing: the finder reports a planted cycle, and only it."""
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert _cycles(graph) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "slam_runner" and len(parts) > 1 else None


def test_slam_runner_layers_point_one_way():
    """runs → backends → sensors/world/truth → maps: nothing imports a layer above its own."""
    wrong = []
    for module, imported in _graph().items():
        layer = _layer(module)
        if layer is None:
            continue
        allowed = SLAM_RUNNER_LAYERS[layer] | {layer}
        wrong += [f"{module} → {target}" for target in sorted(imported) if _layer(target) not in allowed]
    assert not wrong, "imports against the layering:\n" + "\n".join(wrong)


def test_every_slam_runner_part_is_in_the_layering():
    parts = {p.name.removesuffix(".py") for p in (ROOT / "slam_runner").iterdir() if p.suffix == ".py" or p.is_dir()}
    assert parts - {"__init__", "__pycache__"} == set(SLAM_RUNNER_LAYERS)


def test_the_api_uses_slam_runners_maps_and_public_face_only():
    graph = _graph()
    reached = {
        f"{module} → {target}"
        for module, imported in graph.items()
        if module.split(".")[0] == "api"
        for target in imported
        if target.startswith("slam_runner") and target != "slam_runner" and _layer(target) != "maps"
    }
    assert not reached, "the API imports slam_runner internals:\n" + "\n".join(sorted(reached))
