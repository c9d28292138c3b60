"""The ``vsi`` command line: one subcommand per study.

`SUBCOMMANDS` maps each subcommand to the module that implements it. Such a module
provides ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``; adding a
subcommand is one entry here. Modules are imported only when the parser is built, and
should import heavy back ends (Exudyn) inside ``run``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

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


def build_parser() -> argparse.ArgumentParser:
    """The ``vsi`` parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="vsi",
        description="Train–bridge (vehicle–structure) interaction on plane frames.",
    )
    from fe_frame._version import package_version

    parser.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, module_path in SUBCOMMANDS.items():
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

    Input errors (ValueError, OSError) are reported on stderr as one line ``vsi COMMAND: error: ...``
    with exit code 2, failed runs (`SimulationError`) as ``vsi COMMAND: simulation failed: ...``
    with exit code 3, never as a traceback; argparse usage errors exit with 2 as usual.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except (ValueError, OSError) as exc:
        print(f"vsi {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except SimulationError as exc:  # a run that failed (diverged, non-finite): its message names the scenario
        print(f"vsi {args.command}: simulation failed: {_one_line(exc)}", file=sys.stderr)
        return 3


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


if __name__ == "__main__":
    sys.exit(main())
