"""Reading the tool's input files: regular files of bounded size in UTF-8, and TOML of bounded nesting.

Every file format (scenario, structure, sweep and train files, CSV axle lists) is read through
`read_text`, and every TOML text through `parse_toml`, so each refuses the same things the same
way, naming the file:

* anything but a regular file (a FIFO, a device such as ``/dev/zero``, a directory): opening a
  FIFO for reading would wait for a writer forever, a device may never end;
* a file larger than `MAX_INPUT_BYTES` (the largest input, a CSV of 2000 axles, is ~50 kB);
* a file not in UTF-8 (the message gives the line of the first bad byte);
* TOML that does not parse, or whose tables and arrays nest deeper than `MAX_TOML_DEPTH` (the
  deepest valid file nests 4 levels; a file nested thousands deep would otherwise exhaust the
  parser's recursion or that of whatever walks the data afterwards).
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any

from fe_frame.io_safety import read_regular

#: Input files larger than this [bytes] are refused before they are read.
MAX_INPUT_BYTES = 8 * 2**20
#: TOML tables and arrays nested deeper than this are refused.
MAX_TOML_DEPTH = 32


def input_path(path: Any, field: str = "path") -> Path:  # noqa: ANN401 (anything a caller passes is checked)
    """``path`` as a `Path` if it is a text path (str or os.PathLike of str), else ValueError naming ``field``."""
    if not isinstance(path, str | os.PathLike) or isinstance(path, bytes) or isinstance(os.fspath(path), bytes):
        raise ValueError(f"{field}: the file must be given as a path (str or pathlib.Path), got {path!r}")
    return Path(path)


def _path(path: Any) -> Path:  # noqa: ANN401
    return input_path(path, "the file")


def read_bytes(path: str | os.PathLike, *, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The content of the regular file ``path`` (`fe_frame.io_safety.read_regular`, a link the user names
    followed), refused (ValueError naming it) if it is not one or holds more than ``max_bytes`` bytes.

    Raises
    ------
    OSError
        If the file does not exist or cannot be opened.
    ValueError
        If it is not a regular file or holds more than ``max_bytes`` bytes.
    """
    return read_regular(_path(path), limit=max_bytes, follow_links=True)


def read_text(path: str | os.PathLike, *, max_bytes: int = MAX_INPUT_BYTES) -> str:
    """The text of a regular UTF-8 file (`read_bytes`); another encoding is refused naming the file and the byte."""
    p = _path(path)
    data = read_bytes(p, max_bytes=max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ValueError(f"{p}: not a UTF-8 text file (byte {data[exc.start:exc.start + 1]!r} at line {line}); "
                         "save it as UTF-8") from None


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML ``text``; errors (invalid TOML, nesting beyond `MAX_TOML_DEPTH`) are prefixed by ``source``."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:
        data = None
    if data is None or nesting_depth(data) > MAX_TOML_DEPTH:
        raise ValueError(f"{source}: tables or arrays nested more than {MAX_TOML_DEPTH} levels deep; "
                         "no input of the tool nests more than a few") from None
    return data


def load_toml(path: str | os.PathLike) -> tuple[str, dict[str, Any]]:
    """(text, parsed data) of the TOML file ``path`` (`read_text`, then `parse_toml` naming the file)."""
    p = _path(path)
    text = read_text(p)
    return text, parse_toml(text, str(p))


def nesting_depth(data: Any) -> int:
    """Levels of tables and arrays in ``data`` (a scalar: 0), counted without recursion and at most
    ``MAX_TOML_DEPTH + 1`` (the walk stops there)."""
    deepest = 0
    stack = [(data, 0)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, dict | list):
            deepest = max(deepest, depth + 1)
            if depth + 1 > MAX_TOML_DEPTH:  # deep enough to refuse: stop walking
                return depth + 1
            stack.extend((v, depth + 1) for v in (node.values() if isinstance(node, dict) else node))
    return deepest
