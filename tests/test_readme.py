"""The README's composition example runs as printed and does what the README says."""

import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _composition_example() -> str:
    text = README.read_text(encoding="utf-8")
    section = text.split("## Composition: the loop in your own Drake diagram", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_composition_example_runs_and_tracks(capsys):
    code = _composition_example()
    assert 'connect={"control": False}' in code and "configure_simulator" in code
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102
    scenario, context, loop, log = (namespace[k] for k in ("scenario", "context", "loop", "log"))
    # e(0) = y(0) - y_m(0) = C x(0), since x_m(0) = 0 in the paper scenario
    C = scenario.model.C_matrix
    np.testing.assert_allclose(loop.initial_error(context), C @ scenario.initial_state_vector)
    late = log.sample_times() >= scenario.final_time - 5.0
    assert np.abs(log.data()[:, late]).max() < 1e-3
    assert context.get_time() == scenario.final_time
    out = capsys.readouterr().out
    assert out.startswith("e(0) = [0.2 1.  0.2 0.2]")


def _section(title: str) -> str:
    text = README.read_text(encoding="utf-8")
    return text.split(f"\n## {title}\n", 1)[1].split("\n## ", 1)[0]


def test_readme_is_a_front_door_of_at_most_250_lines():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    for title in ("Set-up", "Quick start", "The command line", "How to cite", "The user guide"):
        assert f"\n## {title}\n" in text, title
    # every local link and image points at a file of the repository
    root = README.parent
    for target in re.findall(r"\]\(([^)#:]+)\)", text):
        assert (root / target).exists(), target


def test_setup_commands_are_the_two_the_issue_promises():
    commands = re.findall(r"```bash\n(.*?)\n```", _section("Set-up"), re.S)
    assert commands == [
        "python3 -m venv .venv && . .venv/bin/activate && pip install -e . "
        "&& drake-osprey simulate --out out",
        'python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[test]" '
        "&& python -m pytest",
    ]
    ci = (README.parent / ".ci" / "run").read_text()
    assert commands[1] in ci


@pytest.mark.slow
def test_quick_start_runs_and_prints_the_papers_metrics(capsys):
    code = re.search(r"```python\n(.*?)```", _section("Quick start"), re.S).group(1)
    assert len(code.strip().splitlines()) <= 10
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102
    scenario, result = namespace["scenario"], namespace["result"]
    assert scenario.controller.sign == "exact" and scenario.final_time == 10.0
    t, e = result.t, result.e
    assert t[-1] == 10.0
    # RMS_i = sqrt((1/T) int e_i^2 dt): the run integrates it; a trapezoid over the step
    # log, computed here, overestimates it by O(h^2) (7e-5 relative on this run)
    rms = np.sqrt(np.trapezoid(e**2, t, axis=0) / t[-1])
    mine = np.array(list(result.rms_error().values()))
    np.testing.assert_allclose(mine, rms, rtol=2e-4)
    assert np.all(mine < rms)
    late = t >= 10.0 - 2.5  # the default window: the last quarter of the run
    np.testing.assert_allclose(
        list(result.max_steady_state_error().values()), np.abs(e[late]).max(axis=0), rtol=1e-12
    )
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("RMS error per output: {'pitch_rate': ")
    assert out[1].startswith("max |e| over the last 2.5 s: ")
    assert np.abs(e[late]).max() < 1e-3  # it tracks


def test_command_line_section_lists_every_registered_subcommand():
    from drake_osprey.cli import SUBCOMMANDS

    listed = re.findall(r"^- `([a-z-]+)`: ", _section("The command line"), re.M)
    assert listed == [c.name for c in SUBCOMMANDS]


def test_margins_example_is_the_one_the_margins_page_runs():
    """The README's three lines are the margins page's, which tests/test_margins.py runs and
    checks against the loop's balanced-sensitivity peak."""
    page = (README.parent / "docs" / "margins" / "README.md").read_text(encoding="utf-8")
    ours = re.search(r"```python\n(.*?)```", _section("Stability margins"), re.S).group(1)
    assert ours == re.search(r"```python\n(.*?)```", page, re.S).group(1)
    assert len(ours.strip().splitlines()) == 3
