"""The ``drake-osprey`` command: one module per subcommand, each with ``add(subparsers)``.

``main(argv)`` parses and runs; ``build_parser()`` gives the parser; the exit codes are in
:data:`DESCRIPTION`. ``run()`` is the program (``python -m drake_osprey.cli``): ``main`` on
``sys.argv``, then the exit, without the interpreter's teardown after a finished
``simulate`` (:func:`exit_fast`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from drake_osprey import __version__

__all__ = ["build_parser", "exit_fast", "main", "run"]

#: the top-level --help text (plain text for a terminal)
DESCRIPTION = """drake-osprey: simulate the robust optimal controller of the Osprey UAV paper.

Subcommands:
  simulate    run a scenario (default: the paper's), write Figures 1-6, trajectory.csv,
              summary.json; --scenario FILE and repeatable --set dotted.path=VALUE
  scenario    print the effective scenario (same --scenario/--set) as YAML
  diagram     write the closed loop's Graphviz source (and SVG when Graphviz's dot is installed)
  bench       benchmark against python-control and SciPy (needs python-control and SciPy)
  reproduce   regenerate the paper's Figures 1-6 and Tables 1-4 with a report
  robustness  sweep imperfections (sampling, delay, noise, saturation, model error) and
              find where the tracking specification stops holding

Exit codes:
  0    success
  1    a run failed (diverged, integrator failure, wall-clock limit); its partial
       results are written, marked failed in summary.json
  2    bad input, one line "error: <dotted.path>: <what is wrong>", before anything runs
  3    an output cannot be written, one line naming the path and the OS error
  130  interrupted (Ctrl-C), one line; simulate writes what it has as a failed run,
       reproduce keeps its finished run records
"""

#: subcommand modules, in --help order; each has add(subparsers)
COMMANDS = (
    "simulate",
    "diagram",
    "bench",
    "reproduce",
    "scenario_cmd",
    "robustness",
    "self_tune",
    "tune",
)


#: subcommand name -> its module in drake_osprey.cli (names as typed on the command line)
COMMAND_MODULES = {
    "simulate": "simulate",
    "diagram": "diagram",
    "bench": "bench",
    "reproduce": "reproduce",
    "scenario": "scenario_cmd",
    "robustness": "robustness",
    "self-tune": "self_tune",
    "tune": "tune",
}


class _Retry(Exception):
    """A parse error of the one-subcommand parser: parse again with the full one."""


class _OneCommandParser(argparse.ArgumentParser):
    """The parser with just the subcommand given: its errors are re-raised so that
    :func:`main` parses again with the full parser, which prints the usual message."""

    def error(self, message):
        raise _Retry(message)


def build_parser(only: str | None = None, parser_class=argparse.ArgumentParser):
    """The drake-osprey argument parser: --version and one subcommand per module of
    drake_osprey.cli. ``only``: just that subcommand's module is imported and added
    (what :func:`main` does for a known subcommand: importing all of them, e.g.
    ``bench`` with its report, costs about 20 ms of every run).
    """
    parser = parser_class(
        prog="drake-osprey",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    modules = COMMANDS if only is None else (COMMAND_MODULES[only],)
    for command in modules:
        importlib.import_module(f"drake_osprey.cli.{command}").add(sub)
    exit_codes = DESCRIPTION[DESCRIPTION.index("Exit codes:") :]
    for subparser in sub.choices.values():  # every subcommand's --help lists them too
        subparser.epilog = exit_codes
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
FAST_EXIT_COMMANDS = frozenset({"simulate"})
#: set (to anything but "" or "0") to always end with the interpreter's full teardown
FULL_EXIT_VARIABLE = "DRAKE_OSPREY_FULL_EXIT"


def exit_fast(code: int) -> None:
    """Ends the process with exit status ``code`` after the ``atexit`` handlers and a flush
    of stdout and stderr, but without the interpreter's teardown (freeing every module,
    object and pydrake's C++ statics: about 30 ms of a ``simulate`` process, measured).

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
