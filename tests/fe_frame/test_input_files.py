"""One reader of input files (`fe_frame.input_files`) for every format: regular files only, a size limit,
UTF-8, TOML of bounded nesting; every refusal names the file."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

from fe_frame import input_files
from fe_frame.input_files import MAX_TOML_DEPTH, load_toml, parse_toml, read_text
from fe_frame.vehicles.train_file import load_train
from scenarios.files.scenario_file import load_scenario, parse_scenario
from scenarios.files.structure_file import parse_structure
from scenarios.files.sweep_file import parse_sweep


@pytest.fixture()
def alarm():  # noqa: ANN201
    """Fail (rather than hang the suite) if the code under test blocks for 5 s."""

    def timeout(*_):  # noqa: ANN002, ANN202
        raise TimeoutError("blocked for 5 s")

    old = signal.signal(signal.SIGALRM, timeout)
    signal.alarm(5)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


def test_a_fifo_as_a_scenario_is_refused_without_waiting(tmp_path: Path, alarm) -> None:  # noqa: ANN001
    fifo = tmp_path / "scenario.toml"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match=rf"{fifo} is a FIFO \(named pipe\), not a regular file"):
        load_scenario(fifo)


@pytest.mark.parametrize(("path", "kind"), [("/dev/zero", "a device"), ("/", "a folder")])
def test_a_device_or_a_directory_is_refused(path: str, kind: str, alarm) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match=rf"{path} is {kind}, not a regular file"):
        read_text(path)


def test_a_file_beyond_the_size_limit_is_refused_before_it_is_read(tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    monkeypatch.setattr(input_files, "MAX_INPUT_BYTES", 1000)
    p = tmp_path / "big.toml"
    p.write_text("# " + "x" * 2000 + "\n", encoding="utf-8")
    with pytest.raises(ValueError, match=rf"{p} holds 2003 bytes, more than the 1000"):
        read_text(p, max_bytes=input_files.MAX_INPUT_BYTES)


@pytest.mark.parametrize("text", [
    "a = " + "[" * 5000 + "]" * 5000,  # arrays: the parser's own recursion
    ".".join(["a"] * 5000) + " = 1",  # dotted keys: parsed, but 5000 tables deep for whatever reads them
    "a = " + "{b = " * 3000 + "1" + "}" * 3000,  # inline tables
])
def test_toml_nested_thousands_deep_is_a_named_error(text: str) -> None:
    with pytest.raises(ValueError, match=rf"deep.toml: tables or arrays nested more than {MAX_TOML_DEPTH} levels"):
        parse_toml(text, "deep.toml")


def test_every_file_format_reads_through_the_one_loader(tmp_path: Path) -> None:
    """Scenario, structure, sweep and train files refuse deep nesting and Latin-1 alike, naming the file."""
    deep = "x = " + "[" * 2000 + "]" * 2000 + "\n"
    for parse in (parse_scenario, parse_structure, parse_sweep):
        with pytest.raises(ValueError, match="f.toml: tables or arrays nested more than"):
            parse(deep, source="f.toml")
    for suffix in (".toml", ".csv"):
        p = tmp_path / f"train{suffix}"
        p.write_bytes("# Zürich\nloads = [1.0e5]\n".encode("latin-1"))
        with pytest.raises(ValueError, match=rf"{p}: not a UTF-8 text file .*line 1"):
            load_train(p)


def test_load_toml_gives_text_and_data(tmp_path: Path) -> None:
    p = tmp_path / "a.toml"
    p.write_text('name = "x"\n[t]\nv = [1, 2]\n', encoding="utf-8")
    text, data = load_toml(p)
    assert text.startswith("name") and data == {"name": "x", "t": {"v": [1, 2]}}
    assert parse_toml("a = [[[1]]]", "s") == {"a": [[[1]]]}


@pytest.mark.parametrize("path", [None, b"/tmp/x.toml", 3])
def test_a_path_that_is_not_a_path_is_named(path) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match="the file must be given as a path"):
        read_text(path)
