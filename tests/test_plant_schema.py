"""The ``plant:`` section and the aircraft parameter file: one-line errors naming the field."""

from __future__ import annotations

import pytest

from drake_osprey.aircraft.parameters import AERO_FILE, load_aircraft
from drake_osprey.loop.sixdof import SHIPPED_SCENARIO
from drake_osprey.scenario import load_scenario, paper_scenario
from drake_osprey.simulation import simulate


def test_paper_scenario_flies_the_linear_model():
    assert paper_scenario().plant.kind == "linear"


@pytest.mark.parametrize(
    "override, path",
    [
        ("plant.kind=glider", "plant.kind"),
        ("plant.turbulence=strong", "plant.turbulence"),
        ("plant.airspeed=-3", "plant.airspeed"),
        ("plant.steady_wind=[1, 2]", "plant.steady_wind"),
        ("plant.turbulence_seed=-1", "plant.turbulence_seed"),
    ],
)
def test_bad_plant_fields_name_their_path(override, path):
    with pytest.raises(ValueError, match=rf"^{path}: "):
        load_scenario(SHIPPED_SCENARIO, overrides=[override])


def test_turbulence_needs_the_6dof_plant():
    with pytest.raises(ValueError, match="plant.turbulence: needs kind fixed_wing_6dof"):
        load_scenario(overrides=["plant.turbulence=light"])


def test_unmodelled_imperfections_are_refused_before_running():
    scenario = load_scenario(SHIPPED_SCENARIO, overrides=["imperfections.saturation=[1,1,1,1]"])
    with pytest.raises(ValueError, match="imperfections.saturation: not modelled"):
        simulate(scenario)


def test_aircraft_file_errors(tmp_path):
    text = open(AERO_FILE, encoding="utf-8").read()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("mass: 13.5", "masss: 13.5"))
    with pytest.raises(ValueError, match=r"^aircraft: unknown keys \['masss'\]"):
        load_aircraft(str(bad))
    bad.write_text(text.replace("Jy: 1.135", "Jy: -1.0"))
    with pytest.raises(ValueError, match=r"^aircraft.Jy: must be positive"):
        load_aircraft(str(bad))


def test_robustness_takes_a_6dof_scenario_and_refuses_what_it_does_not_model():
    import dataclasses

    from drake_osprey.studies.robustness import QUICK
    from drake_osprey.studies.robustness.study import _base, check_parameters

    params = dataclasses.replace(
        QUICK, scenario=SHIPPED_SCENARIO, imperfections=("sample_rate",), maps=()
    )
    assert check_parameters(params) is params and _base(params).plant.is_6dof
    for imperfection in ("saturation", "gust_factor"):  # not modelled; the gust is off
        with pytest.raises(ValueError, match=rf"^robustness.imperfections: {imperfection} "):
            check_parameters(dataclasses.replace(params, imperfections=(imperfection,)))
