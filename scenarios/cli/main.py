"""The ``vsi`` command line: one subcommand per study.

`SUBCOMMANDS` maps each subcommand to the module that implements it. Such a module
provides ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``; adding a
subcommand is one entry here. `main` imports only the module of the command it runs: the
others are listed with their ``HELP`` read from their source (`help_line`), so ``vsi --help``
and ``vsi --version`` load no study, back end or plotting library (importing every
subcommand took seconds). Modules should import heavy back ends (Exudyn) inside ``run``.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import importlib.util
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any, TextIO

from fe_frame.errors import SimulationError

#: Subcommand name -> module path (the module provides HELP, add_arguments, run).
SUBCOMMANDS: dict[str, str] = {
    "modes": "scenarios.cli.modes",
    "run": "scenarios.cli.run",
    "compare": "scenarios.cli.compare",
    "vehicles": "scenarios.cli.vehicles",
    "sweep": "scenarios.cli.sweep",
    "plot": "scenarios.cli.plot",
    "check": "scenarios.cli.check",
    "study": "scenarios.cli.study",
    "report": "scenarios.cli.report",
}
#: Subcommands whose figures come from a `scenarios.plotting.plotting_process.PlottingProcess` started
#: before their imports -> the modules it holds; the command finds it as ``args.plotting``.
PLOTTING_PROCESS: dict[str, tuple[str, ...]] = {"check": ("scenarios.check.check_figures",)}
#: Options after which a command draws nothing (help, listings).
_NO_FIGURES = {"-h", "--help", "--list", "--version"}


def help_line(module_path: str) -> str:
    """The ``HELP`` string of subcommand module ``module_path``, read from its source without importing it.

    A module whose ``HELP`` is not a literal string is imported for it.
    """
    spec = importlib.util.find_spec(module_path)
    if spec is not None and spec.origin is not None and spec.origin.endswith(".py"):
        with open(spec.origin, encoding="utf-8") as fh:
            tree = ast.parse(fh.read(), filename=spec.origin)
        for node in tree.body:
            if (isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "HELP" for t in node.targets)
                    and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)):
                return node.value.value
    return importlib.import_module(module_path).HELP


def command_of(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` runs: its first word that is not an option (``vsi`` has no option taking a value)."""
    return next((a for a in argv if not a.startswith("-")), None)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``vsi`` parser with every registered subcommand.

    Parameters
    ----------
    only : str, optional
        Import and give arguments to this subcommand alone (the one being run; "" for none): the
        others are listed with their `help_line`. Default: every subcommand, each imported.
    """
    parser = argparse.ArgumentParser(
        prog="vsi",
        description="Train–bridge (vehicle–structure) interaction on plane frames.",
    )
    from fe_frame._version import package_version

    parser.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, module_path in SUBCOMMANDS.items():
        if only is not None and name != only:
            sub.add_parser(name, help=help_line(module_path))
            continue
        module = importlib.import_module(module_path)
        p = sub.add_parser(
            name, help=module.HELP, description=module.__doc__,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``vsi`` with ``argv`` (default: the process arguments); returns the exit code.

    BLAS runs on one thread in this process and its workers (`fe_frame.parallel.limit_blas_threads`),
    which keep the memory they free (`fe_frame.parallel.retain_freed_memory`).
    Everything printed shows control characters as escapes (`printable_console`): names from
    user files never reach the terminal as escape sequences. Input errors (ValueError, OSError)
    are reported on stderr as one line ``vsi COMMAND: error: ...`` with exit code 2, failed runs
    (`SimulationError`) as ``vsi COMMAND: simulation failed: ...`` with exit code 3, never as a
    traceback; argparse usage errors exit with 2 as usual.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    with printable_console():
        command = command_of(argv)
        plotting = None
        if command in PLOTTING_PROCESS and not _NO_FIGURES.intersection(argv):
            from scenarios.plotting.plotting_process import PlottingProcess

            plotting = PlottingProcess.start(PLOTTING_PROCESS[command])  # on a core the imports leave idle
        try:
            return _main(argv, command, plotting)
        finally:
            if plotting is not None:
                plotting.close()


def _main(argv: list[str], command: str | None, plotting: Any) -> int:
    """`main` once its plotting process (or None) has started."""
    parser = build_parser(command if command in SUBCOMMANDS else "")
    args = parser.parse_args(argv)
    args.plotting = plotting
    from fe_frame.parallel import limit_blas_threads, retain_freed_memory

    # Parallel work runs in processes; within one, multi-threaded BLAS only waits on itself
    # (small dense products and solves were up to 80 times slower on a loaded 2-core machine).
    limit_blas_threads(1)
    retain_freed_memory()  # runs of the same size reuse their temporaries' pages
    try:
        return int(args._run(args) or 0)
    except (ValueError, OSError) as exc:
        print(f"vsi {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except SimulationError as exc:  # a run that failed (diverged, non-finite): its message names the scenario
        print(f"vsi {args.command}: simulation failed: {_one_line(exc)}", file=sys.stderr)
        return 3


def _escapes(keep: str) -> dict[int, str]:
    """str.translate table: control characters (C0 but ``keep``, DEL, C1) and bidirectional overrides as escapes."""
    codes = [*range(0x20), 0x7F, *range(0x80, 0xA0), *range(0x202A, 0x202F), *range(0x2066, 0x206A)]
    return {c: (f"\\x{c:02x}" if c < 0x100 else f"\\u{c:04x}") for c in codes if chr(c) not in keep}


class _Printable:
    """A text stream that writes control characters as visible escapes (``\\x1b``), delegating the rest.

    Names come from user files (a scenario called ``"\\x1b]0;pwned\\x07"``): echoed raw, an escape
    sequence would retitle the terminal, hide text or move the cursor.
    """

    def __init__(self, stream: TextIO, keep: str) -> None:
        self._stream = stream
        self._table = _escapes(keep)

    def write(self, text: str) -> int:
        self._stream.write(text.translate(self._table))
        return len(text)

    def __getattr__(self, name: str) -> Any:  # flush, isatty, encoding, fileno, ...
        return getattr(self._stream, name)


@contextmanager
def printable_console() -> Iterator[None]:
    """While the block runs, ``sys.stdout`` and ``sys.stderr`` show control characters as escapes.

    Newlines and tabs pass; so does the carriage return on stderr, which progress bars redraw with.
    """
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _Printable(saved[0], "\n\t"), _Printable(saved[1], "\n\t\r")
    try:
        yield
    finally:
        sys.stdout, sys.stderr = saved


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


if __name__ == "__main__":
    sys.exit(main())
