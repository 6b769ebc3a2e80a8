"""Flags and helpers shared by several subcommands."""

from __future__ import annotations

from drake_osprey.install_hints import install_hint  # noqa: F401  (the subcommands' hint)


def add_scenario_flags(p) -> None:
    """--scenario FILE and repeatable --set dotted.path=VALUE (simulate, scenario)."""
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="scenario YAML file (default: the paper scenario shipped with the package); "
        "a shipped scenario by name: aerosonde_6dof (the nonlinear 6-DOF Aerosonde)",
    )
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="override one field, VALUE parsed as YAML (repeatable, applied in order), "
        "e.g. --set controller.sign=exact --set final_time=30 --set controller.beta[0][0]=70",
    )


def add_figure_style_flag(p) -> None:
    """--figure-style {panels,paper} (simulate, reproduce): the layout of Figures 1-6."""
    from drake_osprey.io.figures import DEFAULT_FIGURE_STYLE, FIGURE_STYLES

    p.add_argument(
        "--figure-style",
        choices=FIGURE_STYLES,
        default=DEFAULT_FIGURE_STYLE,
        help="panels: one panel per channel with its unit, switching times marked "
        "(default); paper: every channel of a figure on one axis, as in the paper",
    )


def add_parallel_flags(p, dask: bool = True) -> None:
    """--workers N and (``dask``) --dask ADDRESS: where a study's runs go (reproduce,
    robustness, tune)."""
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes (default: all CPUs; never more than the CPUs or the runs)",
    )
    if dask:
        p.add_argument(
            "--dask",
            default=None,
            metavar="ADDRESS",
            help="run on a Dask cluster: its scheduler's address, e.g. tcp://host:8786 "
            "(needs the 'dask' extra)",
        )


def add_html_flag(p) -> None:
    """Adds --html FILE (a self-contained 3D replay page) to the subcommand parser ``p``."""
    p.add_argument(
        "--html",
        default=None,
        metavar="FILE",
        help="also write a self-contained 3D replay page (Meshcat recording) to FILE",
    )


def add_timeout_flag(p) -> None:
    """Adds --timeout SECONDS (the run's wall-clock limit, s) to the subcommand parser ``p``."""
    p.add_argument(
        "--timeout",
        type=float,
        default=None,
        metavar="SECONDS",
        help="wall-clock limit of the run (scenario field wall_clock_limit, default 600 s); "
        "a run that reaches it stops as a failed run (exit 1) with what it computed",
    )


def check_outputs(args, out_dir=None) -> None:
    """Refuses (ValueError, exit 2) every output target that may not be written, before
    anything runs: --out must be absent or a run's folder, --html absent or a regular file
    outside --out."""
    from pathlib import Path

    from drake_osprey.io.files import check_output_dir, check_output_file

    if out_dir is not None:
        check_output_dir(out_dir, "--out")
    html = getattr(args, "html", None)
    if html:
        check_output_file(html, "--html")
        if out_dir is not None:
            out, page = Path(out_dir).resolve(), Path(html).resolve()
            if out == page or out in page.parents:
                raise ValueError(f"--html {html}: must not lie inside --out {out_dir}")


def write_html(args, result) -> None:
    """The replay page, when --html was given and the run has at least two samples (a
    6-DOF run's flies its path: :mod:`drake_osprey.io.replay_6dof`)."""
    if not getattr(args, "html", None) or result is None:
        return
    if len(result.t) < 2:
        print(f"no replay written to {args.html}: the run has fewer than 2 samples")
        return
    if "aircraft_state" in result.extras:  # a 6-DOF run flies its path
        from drake_osprey.io.replay_6dof import write_sixdof_replay_html as write_replay_html
    else:
        from drake_osprey.io.replay import write_replay_html

    print(f"wrote {write_replay_html(result, args.html)}")


def scenario_from_args(args):
    """The effective scenario: --scenario file (or the paper's), then each --set in order,
    then the shortcut flags (--sign, --controller, --final-time, --accuracy, --timeout).
    --controller NAME applies the registered kind's ``scenario_changes``
    (:data:`~drake_osprey.scenario.controllers.CONTROLLER_KINDS`)."""
    from drake_osprey.scenario import load_scenario
    from drake_osprey.scenario.controllers import CONTROLLER_KINDS

    overrides = list(getattr(args, "overrides", None) or [])
    controller = getattr(args, "controller", None)
    if controller is not None:
        overrides += CONTROLLER_KINDS[controller].scenario_changes
    given = {}  # field -> the flag that set it (when no --set sets it too)
    written = {o.split("=", 1)[0].strip() for o in overrides if isinstance(o, str)}
    for flag, path in (
        ("sign", "controller.sign"),
        ("final_time", "final_time"),
        ("accuracy", "simulator.accuracy"),
        ("timeout", "wall_clock_limit"),
    ):
        value = getattr(args, flag, None)
        if value is not None:
            overrides.append((path, value))
            if path not in written:
                given[path] = "--" + flag.replace("_", "-")
    try:
        return load_scenario(
            shipped_scenario(getattr(args, "scenario", None)), overrides=overrides
        )
    except ValueError as err:
        raise ValueError(_named_by_flag(str(err), given)) from None


def _named_by_flag(message: str, given: dict) -> str:
    """``message`` (a one-line error "path: what is wrong") naming the flag that set its
    field (``given``: field -> flag), e.g. "--final-time (final_time): ..."; unchanged
    when no flag set that field."""
    path, sep, rest = message.partition(": ")
    if sep and path in given:
        return f"{given[path]} ({path}): {rest}"
    return message


#: shipped scenario name -> its file in drake_osprey/scenario/data
SHIPPED_SCENARIOS = ("aerosonde_6dof",)


def shipped_scenario(name):
    """``name``, or the shipped scenario file it names (:data:`SHIPPED_SCENARIOS`) when no
    file of that name exists."""
    import os

    if name in SHIPPED_SCENARIOS and not os.path.exists(name):
        from drake_osprey.scenario.schema import PAPER_SCENARIO_FILE

        return os.path.join(os.path.dirname(PAPER_SCENARIO_FILE), f"{name}.yaml")
    return name
