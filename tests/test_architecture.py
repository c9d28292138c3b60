"""The package layout: no import cycle between modules, and dependencies that run one way.

Every ``import`` / ``from … import`` of the three packages is read from the source (module level,
inside functions and under ``TYPE_CHECKING`` alike, since a deferred import is still a dependency),
so a cycle cannot hide behind a lazy import.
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


def test_modules_stay_small():
    """One concept per module: none longer than 400 lines (the issue's bound)."""
    long = {name: n for name, path in modules().items() if (n := len(path.read_text().splitlines())) > 400}
    assert not long, long


# --- the module map (ARCHITECTURE.md) ----------------------------------------------------------

MAP_HEADER = """# Architecture: the module map

The data flow is drawn in the README (section *Architecture*). Here every module, package by
package, with the first paragraph of its docstring. `tests/test_architecture.py` checks that the
import graph has no cycle, that `fe_frame` imports neither `exudyn_models` nor `scenarios`,
that `exudyn_models` does not import `scenarios`, that no module exceeds 400 lines, and that
this map is current (regenerate it with `python tests/test_architecture.py`). Tests mirror the
packages under `tests/`.
"""


def module_map() -> str:
    """ARCHITECTURE.md as the sources say it should read."""
    out = [MAP_HEADER]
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
