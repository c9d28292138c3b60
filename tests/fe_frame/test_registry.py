"""`fe_frame.registry.Registry`: names in registration order, entries imported on first use, clear refusals."""

from __future__ import annotations

import subprocess
import sys

import pytest

from fe_frame.registry import Registry


def test_names_keep_their_order_and_text_entries_resolve_on_first_use() -> None:
    reg: Registry[type] = Registry("part")
    reg.register("b", "fe_frame.registry:Registry")
    reg.register("a", dict)
    assert list(reg) == ["b", "a"] and reg.names() == ("b", "a") and len(reg) == 2
    assert "b" in reg and "c" not in reg
    assert reg["b"] is Registry and reg.resolve("a") is dict
    assert ", ".join(reg) == "b, a"  # what messages and argparse's choices print


def test_unknown_duplicate_and_malformed_entries_are_refused_by_name() -> None:
    reg: Registry[type] = Registry("part")
    reg.register("one", dict)
    with pytest.raises(ValueError, match="part must be one of 'one', got 'two'"):
        reg.resolve("two")
    with pytest.raises(ValueError, match="widget must be one of 'one', got 'two'"):
        reg.check("two", field="widget")
    with pytest.raises(KeyError):
        reg["two"]  # a Mapping's own look-up
    with pytest.raises(ValueError, match="part 'one' is already registered"):
        reg.register("one", list)
    reg.register("one", list, replace=True)
    assert reg["one"] is list
    with pytest.raises(ValueError, match="'package.module:attribute', got 'fe_frame.registry'"):
        reg.register("three", "fe_frame.registry")
    reg.unregister("one")
    assert "one" not in reg


def test_entries_are_checked_when_first_resolved() -> None:
    """Required members and the entry's own name; registration imports and checks nothing."""

    class Good:
        name = "good"
        run = staticmethod(print)

    class Misnamed(Good):
        name = "other"

    reg: Registry[type] = Registry("part", protocol="the Part protocol", members=("name", "run"),
                                   name_attribute="name")
    reg.register("good", Good)
    reg.register("bare", "builtins:dict")
    reg.register("misnamed", Misnamed)
    reg.register("missing", "no_such_module_here:Part")
    assert reg["good"] is Good
    with pytest.raises(TypeError, match=r"part 'bare': <class 'dict'> lacks name, run \(the Part protocol\)"):
        reg["bare"]
    with pytest.raises(TypeError, match="part 'misnamed': .* has name = 'other', not the name it is registered under"):
        reg["misnamed"]
    with pytest.raises(ModuleNotFoundError):
        reg["missing"]


def test_a_text_entry_is_imported_only_when_looked_up() -> None:
    # The standard library's ``wave`` stands for a heavy back end: nothing in fe_frame imports it.
    code = ("import sys\nfrom fe_frame.registry import Registry\nr = Registry('x')\n"
            "r.register('audio', 'wave:open')\n"
            "list(r); r.check('audio'); a = 'wave' in sys.modules\n"
            "f = r['audio']; b = 'wave' in sys.modules\n"
            "print(a, b, f.__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.split() == ["False", "True", "open"], out.stdout + out.stderr
