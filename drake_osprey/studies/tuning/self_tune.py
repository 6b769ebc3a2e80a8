"""The paper's workflow (section 5): adapt the gains online until they converge, freeze
them, re-run the scenario with the frozen gains, compare with eq. (54).

:func:`self_tune` runs episodes of the scenario with ``controller.self_tuning`` set, each
starting from the gains the last one reached, until the convergence criterion holds
(max_i |g_dot_i| / g_i below ``convergence_tolerance`` over the last
``convergence_window`` s of an episode, g_dot from the update law itself), then runs the
scenario with the frozen gains and with the scenario's own gains (eq. 54).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_osprey.equations import SelfTuningLaws
from drake_osprey.scenario import Scenario
from drake_osprey.scenario.tuning import SelfTuningParameters
from drake_osprey.studies.progress import active_progress, announce, command_progress
from drake_osprey.studies.tuning.common import diag_rows, fixed_gain_scenario

__all__ = [
    "SelfTuneInterrupted",
    "SelfTuneResult",
    "check_self_tune",
    "gain_rates",
    "relative_rate",
    "self_tune",
    "write_self_tune",
]


def gain_rates(laws: SelfTuningLaws, e, gains) -> np.ndarray:
    """g_dot (N, 3m) from the update laws at logged e (N, m, output units) and gains
    (N, 3m); each rate in its gain's units per s."""
    m = e.shape[1]
    out = np.zeros_like(gains)
    for j, name in enumerate(("K", "beta", "Lambda")):
        for i in range(m):
            col = j * m + i
            out[:, col] = [laws.rate(name, g, v) for g, v in zip(gains[:, col], e[:, i])]
    return out


def relative_rate(laws, t_e, e, t_g, gains) -> np.ndarray:
    """max_i |g_dot_i| / g_i (1/s) per logged gain sample: e (output units) logged at
    times t_e (s), interpolated to the gains' times t_g (s)."""
    e_at = np.column_stack([np.interp(t_g, t_e, e[:, i]) for i in range(e.shape[1])])
    return np.max(np.abs(gain_rates(laws, e_at, gains)) / np.abs(gains), axis=1)


class SelfTuneInterrupted(KeyboardInterrupt):
    """Ctrl-C (or a study's ``--timeout``) during :func:`self_tune`: ``episodes`` holds the
    finished ones ([(result, GainLog, converged, worst rate)]), ``cause`` the interrupt."""

    def __init__(self, episodes: list, cause: BaseException):
        super().__init__(str(cause))
        self.episodes = episodes
        self.cause = cause


def _episode(current, backend: str, episodes: list):
    """One self-tuning run; a run stopped as interrupted (Ctrl-C) becomes
    :class:`SelfTuneInterrupted` with the finished ``episodes``."""
    from drake_osprey.loop.limits import INTERRUPTED
    from drake_osprey.result import SimulationError
    from drake_osprey.studies.tuning.runs import simulate_with_gains

    try:
        return simulate_with_gains(current, backend)
    except SimulationError as err:
        if err.signal == INTERRUPTED:
            raise SelfTuneInterrupted(episodes, err) from None
        raise


@dataclass
class SelfTuneResult:
    """What :func:`self_tune` found: the episodes, whether the criterion held, the final
    gains, the frozen re-run and the run with the scenario's own gains (eq. 54)."""

    # [(SimulationResult, GainLog, converged, max relative rate in window)]; the result is
    # None for an episode read back from the study folder's record (resumed)
    episodes: list
    converged: bool
    gains: np.ndarray  # final [diag K, diag beta, diag Lambda]
    frozen: object  # SimulationResult with the frozen gains
    paper: object  # SimulationResult with the scenario's gains (eq. 54)
    initial_gains: np.ndarray


def check_self_tune(scenario: Scenario, max_episodes: int, episodes_flag="max_episodes"):
    """One-line ValueErrors for a self-tuning study that cannot run: ``max_episodes`` out
    of [1, STUDY_LIMITS["max_episodes"]], a convergence window (s) longer than the run."""
    from drake_osprey.scenario.budget import check_study_size

    check_study_size(max_episodes, "max_episodes", episodes_flag)
    params = scenario.controller.self_tuning or SelfTuningParameters()
    if params.convergence_window > scenario.final_time:
        raise ValueError(
            f"controller.self_tuning.convergence_window: must not exceed final_time = "
            f"{scenario.final_time:g} s, got {params.convergence_window:g}"
        )


def self_tune(
    scenario: Scenario,
    *,
    initial_K: float | None = 50.0,
    initial_beta: float | None = 10.0,
    max_episodes: int = 4,
    backend: str = "fused",
    progress: bool | None = None,
    out_dir=None,
) -> SelfTuneResult:
    """See module docstring. ``initial_K``/``initial_beta``: the starting gains (times I;
    None: the scenario's). Uses the scenario's ``controller.self_tuning`` or the defaults.
    ``progress``: one display of the runs (at most ``max_episodes`` episodes, the frozen
    re-run and the paper's run) on stderr; None picks a bar or lines, False nothing.
    ``out_dir``: the study folder; each finished episode is saved there and a study with
    the same starting scenario and backend continues from the episodes saved
    (:mod:`~drake_osprey.studies.tuning.self_tune_record`)."""
    from drake_osprey.studies.tuning.common import check_arguments

    check_arguments(scenario, {"backend": backend})
    for name, value in (("initial_K", initial_K), ("initial_beta", initial_beta)):
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if value is not None and not (number and math.isfinite(value) and value > 0):
            raise ValueError(f"{name}: must be a positive number or None, got {value!r}")
    check_self_tune(scenario, max_episodes)
    runs = (scenario, initial_K, initial_beta, max_episodes, backend, out_dir)
    if progress is False:
        return _self_tune(*runs)
    with command_progress("self-tune", max_episodes + 2, enabled=progress):
        return _self_tune(*runs)


def _finished(name: str) -> None:
    display = active_progress()
    if display is not None:
        display.update(True, name)


def _adapting(scenario, gains, params):
    """``scenario`` with the self-tuning controller ``params`` starting from ``gains``."""
    fixed = fixed_gain_scenario(scenario, gains)
    return fixed.replace(controller=dataclasses.replace(fixed.controller, self_tuning=params))


def _self_tune(
    scenario, initial_K, initial_beta, max_episodes, backend, out_dir
) -> SelfTuneResult:
    """The runs of :func:`self_tune`."""
    from drake_osprey.studies.tuning import self_tune_record as record
    from drake_osprey.studies.tuning.runs import gains_of

    params = scenario.controller.self_tuning or SelfTuningParameters()
    params = dataclasses.replace(params, adapt=True)
    m = scenario.model.m
    controller = scenario.controller
    changes = {"self_tuning": params}
    if initial_K is not None:
        changes["K"] = diag_rows([initial_K] * m)
    if initial_beta is not None:
        changes["beta"] = diag_rows([initial_beta] * m)
    start = scenario.replace(controller=dataclasses.replace(controller, **changes))
    initial = gains_of(start.controller)
    laws = SelfTuningLaws.from_parameters(params)
    lower, upper = (
        np.repeat([params.K_bounds[j], params.beta_bounds[j], params.Lambda_bounds[j]], m)
        for j in (0, 1)
    )
    digest = record.study_hash(start, backend)
    episodes = [] if out_dir is None else record.load_episodes(out_dir, digest, m)
    episodes = episodes[:max_episodes]
    for k in range(len(episodes)):
        _finished(f"episode {k + 1} (resumed)")
    if episodes:
        announce(f"resumed {len(episodes)} finished episode(s) from {out_dir}")
        # written again, so that this invocation keeps it (io/study_folder.py)
        record.save_episodes(out_dir, episodes, digest)
    converged = bool(episodes) and episodes[-1][2]
    # the projection holds the bounds to within one integrator step: clip the overshoot
    gains = np.clip(episodes[-1][1].final(), lower, upper) if episodes else None
    current = start if gains is None else _adapting(start, gains, params)
    try:  # a KeyboardInterrupt (Ctrl-C, --timeout) anywhere: the finished episodes kept
        while len(episodes) < max_episodes and not converged:
            announce(f"episode {len(episodes) + 1} of at most {max_episodes}: adapting the gains")
            result, log = _episode(current, backend, episodes)
            _finished(f"episode {len(episodes) + 1}")
            rate = relative_rate(laws, result.t, result.e, log.t, log.gains)
            window = log.t >= log.t[-1] - params.convergence_window
            worst = float(np.max(rate[window]))
            converged = worst < params.convergence_tolerance
            episodes.append((result, log, converged, worst))
            if out_dir is not None:
                record.save_episodes(out_dir, episodes, digest)
            gains = np.clip(log.final(), lower, upper)
            current = _adapting(current, gains, params)
    except SelfTuneInterrupted:
        raise
    except KeyboardInterrupt as err:
        if out_dir is not None and episodes:  # whole on disk, whatever was interrupted
            record.save_episodes(out_dir, episodes, digest)
        raise SelfTuneInterrupted(episodes, err) from None
    from drake_osprey.simulation import simulate

    announce("re-running with the frozen gains, then with eq. (54)'s")
    frozen = simulate(fixed_gain_scenario(scenario, gains), backend=backend)
    _finished("frozen gains")
    paper = simulate(
        scenario.replace(controller=dataclasses.replace(controller, self_tuning=None)),
        backend=backend,
    )
    _finished("eq. (54)'s gains")
    return SelfTuneResult(episodes, converged, gains, frozen, paper, initial)


def write_self_tune(result: SelfTuneResult, out_dir, command: str, params=None) -> Path:
    """gains.png, self_tuning.md, tuned_gains.yaml, tuned_scenario.yaml, self_tuning.json."""
    from drake_osprey.io.atomic import write_text
    from drake_osprey.io.files import write_json
    from drake_osprey.scenario.yaml_io import dump_yaml
    from drake_osprey.studies.tuning.common import fmt, gains_fragment, markdown_table, render
    from drake_osprey.studies.tuning.figures import plot_gains
    from drake_osprey.studies.tuning.runs import GainLog, gains_of

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paper = result.paper
    scenario = paper.scenario
    params = params or SelfTuningParameters()
    m = scenario.model.m
    names = paper.output_names
    # the episodes' gain logs end to end
    t, g, offset, starts, switches = [], [], 0.0, [], []
    switching = scenario.reference_command.switching_times()
    for k, (_, log, _, _) in enumerate(result.episodes):
        t.append(log.t + offset)
        g.append(log.gains)
        if k:
            starts.append(offset)
        switches += [offset + s for s in switching if 0 < s < log.t[-1]]
        offset += log.t[-1]
    log = GainLog(np.concatenate(t), np.concatenate(g), m)
    reference = gains_of(scenario.controller)
    plot_gains(
        log,
        names,
        reference,
        output_units=scenario.model.output_units,
        switching_times=switches,
        episodes=starts,
    ).savefig(out / "gains.png", dpi=110)
    rows = []
    for j, gain in enumerate(("K", "beta", "Lambda")):
        for i, name in enumerate(names):
            k = j * m + i
            rows.append(
                [
                    f"{gain} ({name})",
                    fmt(result.initial_gains[k]),
                    fmt(result.gains[k]),
                    fmt(reference[k]),
                ]
            )
    gain_table = markdown_table(["gain", "start", "converged (frozen)", "eq. (54)"], rows)
    metric_rows = []
    for label, run in (("frozen self-tuned", result.frozen), ("eq. (54)", paper)):
        rms = run.rms_error()
        metric_rows.append(
            [
                label,
                *[fmt(rms[n]) for n in names],
                fmt(run.mean_squared_error()),
                fmt(run.performance_index()),
            ]
        )
    metric_table = markdown_table(
        ["gains", *[f"RMS e ({n})" for n in names], "MSE", "J"], metric_rows
    )
    episodes = [
        {
            "episode": k + 1,
            "converged": c,
            "max_relative_rate_in_window": w,
            "final_gains": lg.final().tolist(),
        }
        for k, (_, lg, c, w) in enumerate(result.episodes)
    ]
    verdict = (
        f"the criterion held in episode {len(result.episodes)} (max relative rate "
        f"{result.episodes[-1][3]:.3g} 1/s)."
        if result.converged
        else f"the criterion did not hold within {len(result.episodes)} episodes (last max "
        f"relative rate {result.episodes[-1][3]:.3g} 1/s): the gains are not converged."
    )
    text = render(
        "self_tuning.md",
        command=command,
        dead_zone=params.dead_zone,
        gamma_K=params.gamma_K,
        gamma_beta=params.gamma_beta,
        K_bounds=list(params.K_bounds),
        beta_bounds=list(params.beta_bounds),
        initial_K=fmt(result.initial_gains[0]),
        initial_beta=fmt(result.initial_gains[m]),
        tolerance=params.convergence_tolerance,
        window=params.convergence_window,
        final_time=scenario.final_time,
        converged_text=verdict,
        gain_table=gain_table,
        metric_table=metric_table,
    )
    write_text(out / "self_tuning.md", text)
    from pydrake.common.yaml import yaml_dump

    write_text(out / "tuned_gains.yaml", yaml_dump(gains_fragment(result.frozen.scenario)))
    write_text(out / "tuned_scenario.yaml", dump_yaml(result.frozen.scenario))
    write_json(
        out / "self_tuning.json",
        {
            "converged": result.converged,
            "episodes": episodes,
            "gains": result.gains.tolist(),
            "eq54_gains": reference.tolist(),
            "frozen": {
                "rms_error": result.frozen.rms_error(),
                "J": result.frozen.performance_index(),
                "mean_squared_error": result.frozen.mean_squared_error(),
            },
            "eq54": {
                "rms_error": paper.rms_error(),
                "J": paper.performance_index(),
                "mean_squared_error": paper.mean_squared_error(),
            },
        },
    )
    return out / "self_tuning.md"
