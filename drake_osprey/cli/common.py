"""Flags and helpers shared by several subcommands."""

from __future__ import annotations


def add_scenario_flags(p) -> None:
    """--scenario FILE and repeatable --set dotted.path=VALUE (simulate, scenario)."""
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="scenario YAML file (default: the paper scenario shipped with the package)",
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


def add_html_flag(p) -> None:
    p.add_argument(
        "--html",
        default=None,
        metavar="FILE",
        help="also write a self-contained 3D replay page (Meshcat recording) to FILE",
    )


def write_html(args, result) -> None:
    if getattr(args, "html", None) and result is not None:
        from drake_osprey.io.replay import write_replay_html

        print(f"wrote {write_replay_html(result, args.html)}")


def scenario_from_args(args):
    """The effective scenario: --scenario file (or the paper's), then each --set in order,
    then the shortcut flags (--sign, --controller, --final-time, --accuracy); validated."""
    from drake_osprey.scenario import load_scenario

    overrides = list(getattr(args, "overrides", None) or [])
    for flag, path in (
        ("sign", "controller.sign"),
        ("controller", "controller.kind"),
        ("final_time", "final_time"),
        ("accuracy", "simulator.accuracy"),
    ):
        value = getattr(args, flag, None)
        if value is not None:
            overrides.append((path, value))
    return load_scenario(getattr(args, "scenario", None), overrides=overrides)
