"""The README's composition example runs as printed and does what the README says."""

import re
from pathlib import Path

import numpy as np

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
