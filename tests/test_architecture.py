"""The package layout: no import cycle between modules, dependencies that run one way between the
packages and, inside `fe_frame`, up through its layers.

Every ``import`` / ``from … import`` of the three packages is read from the source (module level,
inside functions and under ``TYPE_CHECKING`` alike, since a deferred import is still a dependency),
so neither a cycle nor a layer violation can hide behind a lazy import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("fe_frame", "exudyn_models", "scenarios")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


def imports_of(path: Path, known: set[str]) -> set[str]:
    """The project modules ``path`` imports (a ``from pkg import name`` counts ``pkg.name`` if it is a module)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] in PACKAGES}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] not in PACKAGES:
                continue
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in known else node.module)
    return found & known


def graph() -> dict[str, set[str]]:
    mods = modules()
    known = set(mods)
    g = {}
    for name, path in mods.items():
        # a package's __init__ re-exporting its own modules is not a dependency of those modules on it
        g[name] = {m for m in imports_of(path, known) if m != name}
    return g


def find_cycle(g: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``g`` (as a closed path), or None; a package __init__ is left out of paths through it."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(g[n]):
            if is_init_reexport(n, m):
                continue
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (c := visit(m)):
                return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(g):
        if n not in state and (c := visit(n)):
            return c
    return None


def is_init_reexport(importer: str, imported: str) -> bool:
    """A package's __init__ importing from below itself (its public API): not a cycle by itself."""
    return (ROOT / importer.replace(".", "/") / "__init__.py").exists() and imported.startswith(importer + ".")


def test_no_import_cycle():
    cycle = find_cycle(graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_a_cycle_is_found_when_there_is_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


@pytest.mark.parametrize(("package", "forbidden"), [
    ("fe_frame", ("exudyn_models", "scenarios")),  # fe_frame must work without Exudyn
    ("exudyn_models", ("scenarios",)),
])
def test_dependencies_run_one_way(package, forbidden):
    bad = sorted(f"{a} -> {b}" for a, deps in graph().items() if a.split(".")[0] == package
                 for b in deps if b.split(".")[0] in forbidden)
    assert not bad, bad


#: The layers of `fe_frame`, lowest first: a module imports its own layer and the layers before it,
#: never a later one. Each entry names subpackages or top-level modules (``fe_frame.scenario``).
FE_FRAME_LAYERS: tuple[tuple[str, ...], ...] = (
    # input checks and ranges, the version, exceptions, registries, safe files, process pools: no physics
    ("_checks", "_version", "errors", "registry", "io_safety", "input_files", "ranges", "parallel"),
    ("structure",),  # what a structure is: sections, frames, beams, cracks
    ("fem",),  # the FE model of a structure: mesh, matrices, modes, reduced bases, named structures, deck operator
    ("vehicles",),  # what a train is, its prescribed motion and where its wheels are on the deck
    ("track",),  # the rail: irregularities, contact laws
    ("codes",),  # the EN rules as formulas of structures and trains
    ("reduction_choice", "scenario", "time_grid"),  # one passage: its structure, train, time grid, reduction
    ("run_metadata",),  # what every back end records about a run
    ("result_tables",),  # a result as tables
    ("results",),  # the result every back end returns
    ("post",),  # post-processing of any result, whichever back end ran it
    ("reduction",),  # choosing and judging a reduced structure for a passage
    ("backend",),  # the back-end contract: options, the plausibility finish every back end applies
    ("solver",),  # the reference back end and the moving-load fast path
    ("dynamic_check",),  # the EN 1991-2 dynamic check, which runs the solver
)


def layer_of(module: str, package: str = "fe_frame") -> str | None:
    """The subpackage or top-level module of ``package`` that ``module`` belongs to (None: the package itself)."""
    parts = module.split(".")
    return parts[1] if parts[0] == package and len(parts) > 1 else None


def subpackage_graph(g: dict[str, set[str]], package: str) -> dict[str, set[str]]:
    """``g`` collapsed onto the subpackages (and top-level modules) of ``package``."""
    out: dict[str, set[str]] = {}
    for a, deps in g.items():
        if (la := layer_of(a, package)) is None:
            continue
        out.setdefault(la, set()).update(lb for b in deps if (lb := layer_of(b, package)) not in (None, la))
    for deps in list(out.values()):
        for b in deps:
            out.setdefault(b, set())
    return out


def layer_violations(g: dict[str, set[str]], layers: tuple[tuple[str, ...], ...],
                     package: str = "fe_frame") -> list[str]:
    """Every import of ``g`` from a lower layer of ``package`` into a higher one, and every unplaced part."""
    rank = {name: i for i, names in enumerate(layers) for name in names}
    parts = set(subpackage_graph(g, package))
    bad = [f"{name} is in no layer" for name in sorted(parts - set(rank))]
    bad += sorted(f"{a} -> {b} ({layer_of(a, package)} is below {layer_of(b, package)})" for a, deps in g.items()
                  if layer_of(a, package) in rank for b in deps
                  if layer_of(b, package) in rank and rank[layer_of(b, package)] > rank[layer_of(a, package)])
    return bad


def test_fe_frame_imports_only_down_its_layers():
    bad = layer_violations(graph(), FE_FRAME_LAYERS)
    assert not bad, bad


@pytest.mark.parametrize("package", PACKAGES)
def test_no_cycle_between_subpackages(package):
    cycle = find_cycle(subpackage_graph(graph(), package))
    assert cycle is None, f"{package}: subpackage cycle " + " -> ".join(cycle)


def test_a_layer_violation_is_found_when_there_is_one():
    layers = (("low",), ("high",))
    g = {"fe_frame.low.a": set(), "fe_frame.high.b": {"fe_frame.low.a"}}
    assert layer_violations(g, layers) == []
    g["fe_frame.low.a"] = {"fe_frame.high.b"}  # the lower layer reaching up
    assert layer_violations(g, layers) == ["fe_frame.low.a -> fe_frame.high.b (low is below high)"]
    g["fe_frame.new.c"] = set()
    assert layer_violations(g, layers)[0] == "new is in no layer"
    assert find_cycle(subpackage_graph(g, "fe_frame")) == ["high", "low", "high"]


def test_modules_stay_small():
    """One concept per module: none longer than 400 lines."""
    long = {name: n for name, path in modules().items() if (n := len(path.read_text().splitlines())) > 400}
    assert not long, long


# --- the module map (ARCHITECTURE.md) ----------------------------------------------------------

MAP_HEADER = """# Architecture: the module map

The data flow is drawn in the README (section *Architecture*). Here every module, package by
package, with the first paragraph of its docstring. `tests/test_architecture.py` checks that the
import graph has no cycle, between modules or between subpackages, that `fe_frame` imports
neither `exudyn_models` nor `scenarios`, that `exudyn_models` does not import `scenarios`, that
`fe_frame` imports only down its layers (below), that no module exceeds 400 lines, and that
this map is current (regenerate it with `python tests/test_architecture.py`). Tests mirror the
packages under `tests/`.

## The layers of `fe_frame`

A module imports its own layer and those before it, never a later one (`FE_FRAME_LAYERS`):

{layers}

What a thing *is* comes first: structures, then their FE model (mesh, matrices, modes, reduced
bases, the deck operator that evaluates it at points along the deck, and the thesis's structures,
whose cracks sit at mesh points); trains, with their prescribed motion and where their wheels sit
on that deck; the rail; and the EN rules as formulas of them (the EN 1990 cut-off frequency, the
EN 1991-2 damping and limits, the HSLM-A trains). Then the scenario of one passage and the result
type. Post-processing works on a result, whichever back end made it, so it sits below everything
that makes results: the reduction of a structure for a passage (judged on post-processed peaks),
the back-end contract, the solvers (which filter with it), and on top the EN 1991-2 dynamic
check, which runs the solver.
"""


def layers_text() -> str:
    """The layer list of ARCHITECTURE.md, lowest first."""
    return "\n".join(f"{i}. " + ", ".join(f"`{name}`" for name in names)
                      for i, names in enumerate(FE_FRAME_LAYERS, start=1))


def module_map() -> str:
    """ARCHITECTURE.md as the sources say it should read."""
    out = [MAP_HEADER.format(layers=layers_text())]
    for pkg in PACKAGES:
        out += [f"## `{pkg}`", ""]
        for name, path in sorted(modules().items()):
            if name.split(".")[0] != pkg:
                continue
            doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
            out.append(f"- `{name}` — {' '.join(doc.split(chr(10) * 2)[0].split())}")
        out.append("")
    return "\n".join(out)


def test_every_module_has_a_docstring():
    bare = [n for n, p in modules().items() if not ast.get_docstring(ast.parse(p.read_text(encoding="utf-8")))]
    assert not bare, bare


def test_architecture_md_is_current():
    assert (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8") == module_map(), (
        "ARCHITECTURE.md is out of date: run `python tests/test_architecture.py`")


if __name__ == "__main__":
    (ROOT / "ARCHITECTURE.md").write_text(module_map(), encoding="utf-8")
    print(f"wrote {ROOT / 'ARCHITECTURE.md'}")
