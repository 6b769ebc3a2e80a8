"""The ``drake-osprey`` command: one module per subcommand, each with ``add(subparsers)``,
listed in :data:`SUBCOMMANDS`, the one registry that the parser, the help texts (each
subcommand's one-line summary) and the fast exit read.

``main(argv)`` parses and runs; ``build_parser()`` gives the parser; the exit codes are in
:data:`EXIT_CODES`. ``run()`` is the program (``python -m drake_osprey.cli``): ``main`` on
``sys.argv``, then the exit, without the interpreter's teardown after a finished
``simulate`` (:func:`exit_fast`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from dataclasses import dataclass

from drake_osprey import __version__

__all__ = [
    "SUBCOMMANDS",
    "Subcommand",
    "build_parser",
    "command_summary",
    "exit_fast",
    "main",
    "run",
]


@dataclass(frozen=True)
class Subcommand:
    """One subcommand. ``name``: as typed on the command line. ``module``: its module in
    ``drake_osprey.cli``, whose ``add(subparsers)`` adds its parser. ``summary``: one line,
    listed by ``drake-osprey --help``. ``fast_exit``: the finished process ends with
    :func:`drake_osprey.cli.exit_fast` (the subcommand writes nothing at exit)."""

    name: str
    module: str
    summary: str
    fast_exit: bool = False


#: every subcommand, in the order of the top-level help
SUBCOMMANDS = (
    Subcommand(
        name="simulate",
        module="simulate",
        summary="run a scenario (default: the paper's) and write Figures 1-6, trajectory.csv "
        "and summary.json",
        fast_exit=True,
    ),
    Subcommand(
        name="diagram",
        module="diagram",
        summary="write the closed loop's Graphviz source (and SVG when Graphviz's dot is "
        "installed)",
    ),
    Subcommand(
        name="bench",
        module="bench",
        summary="benchmark against python-control and SciPy (needs both installed)",
    ),
    Subcommand(
        name="reproduce",
        module="reproduce",
        summary="regenerate the paper's Figures 1-6 and Tables 1-4 and write report.md",
    ),
    Subcommand(
        name="scenario",
        module="scenario_cmd",
        summary="print the effective scenario (after --scenario and --set) as YAML",
    ),
    Subcommand(
        name="robustness",
        module="robustness",
        summary="sweep imperfections and find where the tracking specification stops holding",
    ),
    Subcommand(
        name="margins",
        module="margins",
        summary="gain, phase, delay and disk margins of the linearized loop, with Bode and "
        "Nyquist figures",
    ),
    Subcommand(
        name="self-tune",
        module="self_tune",
        summary="adapt the gains online until they converge, freeze them, re-run (section 5)",
    ),
    Subcommand(
        name="tune",
        module="tune",
        summary="search gains (CMA-ES over Monte Carlo draws) for an objective and constraints",
    ),
    Subcommand(
        name="aircraft-compare",
        module="aircraft",
        summary="fly the reference on the linearized and the nonlinear 6-DOF Aerosonde "
        "(still air, 1-cos gust, Dryden) and tabulate where the controller holds",
    ),
)


def command_summary(name: str) -> str:
    """The one-line summary of subcommand ``name`` (the ``help`` of its parser)."""
    for command in SUBCOMMANDS:
        if command.name == name:
            return command.summary
    raise KeyError(name)


#: the top-level --help text before the list of subcommands (plain text for a terminal)
DESCRIPTION = """drake-osprey: simulate the robust optimal controller of the Osprey UAV paper.

simulate, scenario, self-tune and tune read a scenario: --scenario FILE (default: the
paper's) and repeatable --set dotted.path=VALUE. drake-osprey NAME --help describes NAME.
"""

#: the exit codes, the epilog of every --help
EXIT_CODES = """Exit codes:
  0    success
  1    a run failed (diverged, integrator failure, wall-clock limit); its partial
       results are written, marked failed in summary.json
  2    bad input, one line "error: <dotted.path>: <what is wrong>", before anything runs
  3    an output cannot be written, one line naming the path and the OS error
  130  interrupted (Ctrl-C), one line; simulate writes what it has as a failed run,
       reproduce keeps its finished run records
"""

#: subcommand name -> its module in drake_osprey.cli (from :data:`SUBCOMMANDS`)
COMMAND_MODULES = {command.name: command.module for command in SUBCOMMANDS}


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr (exit 2):
    ``<prog>: error: <message> (see <prog> --help)``, not the usage block."""

    def error(self, message):
        """Prints ``message`` (a parse error, not a quantity: dimensionless) in one line
        and exits 2."""
        self.exit(2, f"{self.prog}: error: {_one_line(message)} (see {self.prog} --help)\n")


class _Retry(Exception):
    """A parse error of the one-subcommand parser: parse again with the full one."""


class _OneCommandParser(OneLineParser):
    """The parser with just the subcommand given: its errors are re-raised so that
    :func:`main` parses again with the full parser, which prints the usual message."""

    def error(self, message):
        raise _Retry(message)


def build_parser(only: str | None = None, parser_class=OneLineParser):
    """The drake-osprey argument parser: --version and one subcommand per module of
    drake_osprey.cli. ``only``: just that subcommand's module is imported and added
    (what :func:`main` does for a known subcommand: importing all of them, e.g.
    ``bench`` with its report, would load modules the subcommand never uses).
    """
    parser = parser_class(
        prog="drake-osprey",
        description=DESCRIPTION,
        epilog=EXIT_CODES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, title="subcommands")
    modules = [c.module for c in SUBCOMMANDS if only is None or c.name == only]
    for module in modules:
        importlib.import_module(f"drake_osprey.cli.{module}").add(sub)
    for subparser in sub.choices.values():  # every subcommand's --help lists them too
        subparser.epilog = EXIT_CODES
        subparser.formatter_class = argparse.RawDescriptionHelpFormatter
    return parser


def _one_line(text: str) -> str:
    """Whitespace collapsed, terminal control characters replaced, length capped."""
    text = " ".join(str(text).split())
    text = "".join(c if c.isprintable() else "?" for c in text)
    return text if len(text) <= 2000 else text[:1996] + " ..."


def main(argv=None) -> int:
    """The drake-osprey command: parses ``argv`` (default sys.argv[1:]), runs the subcommand and
    returns its exit code (0 ok, 1 failed run, 2 bad input with a one-line error,
    3 an output that cannot be written, 130 interrupted).
    """
    from drake_osprey.io.files import OutputError

    argv = sys.argv[1:] if argv is None else list(argv)
    args = None
    if argv and argv[0] in COMMAND_MODULES:
        try:
            args = build_parser(argv[0], _OneCommandParser).parse_args(argv)
        except _Retry:
            args = None  # the full parser below prints the error (and exits 2)
    if args is None:
        args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except ValueError as err:
        print(f"error: {_one_line(err)}", file=sys.stderr)
        return 2
    except OutputError as err:
        print(f"error: {_one_line(err)}", file=sys.stderr)
        return 3
    except OSError as err:
        where = err.filename if err.filename is not None else "output"
        print(f"error: {_one_line(f'{where}: {err.strerror or err}')}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


#: subcommands whose finished process ends with :func:`exit_fast` (writes nothing at exit)
FAST_EXIT_COMMANDS = frozenset(c.name for c in SUBCOMMANDS if c.fast_exit)
#: set (to anything but "" or "0") to always end with the interpreter's full teardown
FULL_EXIT_VARIABLE = "DRAKE_OSPREY_FULL_EXIT"


def exit_fast(code: int) -> None:
    """Ends the process with exit status ``code`` after the ``atexit`` handlers and a flush
    of stdout and stderr, but without the interpreter's teardown (freeing every module,
    object and pydrake's C++ statics: work that no one waits for once the outputs are
    closed, but that the caller of a finished ``simulate`` would).

    Everything a run writes is closed before this (atomic writes, published folders); the
    teardown only frees memory. It falls back to ``sys.exit(code)`` (the full teardown)
    when another thread is alive, ``code`` is not 0 or 1, a flush fails (the normal exit
    then reports it as usual), the interpreter has no ``atexit._run_exitfuncs``,
    :data:`FULL_EXIT_VARIABLE` is set, or a profiler or tracer is active (``python -m
    cProfile``, ``trace``, a debugger: they write their results after the program returns).
    """
    import atexit
    import threading

    run_exitfuncs = getattr(atexit, "_run_exitfuncs", None)
    if (
        code not in (0, 1)
        or run_exitfuncs is None
        or threading.active_count() > 1
        or sys.getprofile() is not None
        or sys.gettrace() is not None
        or os.environ.get(FULL_EXIT_VARIABLE, "") not in ("", "0")
    ):
        sys.exit(code)
    run_exitfuncs()  # logging's flush, coverage's data file, weakref finalizers, ...
    try:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
    except (OSError, ValueError):
        sys.exit(code)
    os._exit(code)


def run() -> None:
    """The ``drake-osprey`` program: :func:`main` on ``sys.argv``, then exits with its code;
    a command of :data:`FAST_EXIT_COMMANDS` ends with :func:`exit_fast`."""
    argv = sys.argv[1:]
    code = main(argv)
    if argv and argv[0] in FAST_EXIT_COMMANDS:
        exit_fast(code)
    sys.exit(code)
