"""The scenario format: schemas/scenario-v1.json is the one source of truth, and
every malformed or ill-fitting scenario is a one-line ScenarioError naming the key."""
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fe2flex.errors import ScenarioError
from fe2flex.model import FlexModel, WheelCluster
from fe2flex.simulation.profiles import Ramp, Sine, Step, Table
from fe2flex.simulation.scenario import (default_scenario, parse_scenario, scenario_from_text,
                                         scenario_spec)
from fe2flex.formats.schema import schema_text


def model(N=4, K=4, kinds=None):
    """A small model with N modes and K wheels (the numbers matter only for sizes)."""
    g = np.tile([0.0, 0.0, 1.0], (K, 1))
    s = np.tile([1.0, 0.0, 0.0], (K, 1))
    kinds = kinds or ("vscmg",) * K
    w = WheelCluster(np.zeros((K, 3)), g, s, np.ones(K), *(np.full(K, 0.1),) * 4, kind=kinds)
    eye = np.eye(N)
    return FlexModel(mass=10.0, first_moment=np.zeros(3), inertia=np.eye(3), frequency=np.ones(N),
                     modal_mass=eye, modal_stiffness=eye, modal_damping=0 * eye, L=np.zeros((N, 3)),
                     S=np.zeros((N, 3)), G=np.zeros((N, 3, 3)), P=np.zeros((N, N, 3)),
                     H=np.zeros((N, N, 3, 3)), wheels=w)


def error(text, m=None):
    with pytest.raises(ScenarioError) as e:
        sc = scenario_from_text(text, "s.toml")
        if m is not None:
            sc.fitted(m)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


def test_empty_scenario_is_a_free_drift_from_rest_with_the_schema_defaults():
    sc = default_scenario().fitted(model())
    raw = json.loads(schema_text("scenario-v1.json"))
    sim = {k["name"]: k["default"] for k in raw["sections"][0]["keys"]}
    assert sc.duration == sim["duration"] and sc.rtol == sim["rtol"] and sc.integrator == "auto"
    assert sc.inputs == ()
    np.testing.assert_array_equal(sc.initial["quaternion"], [1, 0, 0, 0])
    for k in ("omega", "velocity", "position"):
        np.testing.assert_array_equal(sc.initial[k], np.zeros(3))
    assert sc.initial["eps"].shape == (4,) and not sc.initial["eps"].any()
    assert sc.initial["wheel_speed"].shape == (4,)


def test_default_thresholds_are_1000_rtol():
    sc = scenario_from_text("[simulation]\nrtol = 1e-11\n")
    assert sc.check_momentum == pytest.approx(1e-8) and sc.check_energy == pytest.approx(1e-8)


def test_parser_knows_exactly_the_keys_the_schema_lists():
    raw = json.loads(schema_text("scenario-v1.json"))
    for section in raw["sections"]:
        assert list(scenario_spec()[section["name"]].keys) == [k["name"] for k in section["keys"]]
        for k in section["keys"]:
            assert k["units"], (section["name"], k["name"])


def _profile_reference(raw: dict, t: float) -> float:
    """u(t) of an [[input]] table by schemas/scenario.md's profile table."""
    kind = raw.get("profile", "constant")
    before = raw.get("before", 0.0)
    if kind == "step":
        return before if t < raw["time"] else raw["after"]
    if kind == "ramp":
        a, b = raw["start"], raw["end"]
        return before if t <= a else raw["after"] if t >= b else before + (raw["after"] - before) * (t - a) / (b - a)
    if kind == "sine":
        return raw.get("offset", 0.0) + raw["amplitude"] * np.sin(2 * np.pi * raw["frequency"] * t
                                                                 + raw.get("phase", 0.0))
    if kind == "table":
        times, values = raw["times"], raw["values"]
        if t >= times[-1]:
            return values[-1]
        j = max(i for i, x in enumerate(times) if x <= t) if t >= times[0] else 0
        if t < times[0]:
            return values[0]
        return values[j] + (values[j + 1] - values[j]) * (t - times[j]) / (times[j + 1] - times[j])
    raise AssertionError(f"no reference for profile {kind!r}: add it here")


def test_every_sample_scenario_parses_to_the_numbers_its_file_holds():
    import tomllib
    from pathlib import Path
    from fe2flex.simulation.scenario import load_scenario
    files = sorted((Path(__file__).parents[1] / "sample_meshes" / "scenarios").glob("*.toml"))
    assert len(files) >= 3
    for f in files:
        raw, sc = tomllib.loads(f.read_text()), load_scenario(f)
        for key, v in raw.get("simulation", {}).items():
            assert getattr(sc, key) == v, (f.name, key)
        for key, v in raw.get("initial", {}).items():
            np.testing.assert_array_equal(sc.initial[key], v, err_msg=f"{f.name} [initial].{key}")
        inputs = raw.get("input", [])
        assert [i.number for i in sc.inputs] == list(range(1, len(inputs) + 1)), f.name
        for spec, want in zip(sc.inputs, inputs):
            for key in ("wheel", "axis", "kind", "load", "mode"):
                assert getattr(spec, key) == want.get(key), (f.name, spec.number, key)
            if "direction" in want:
                np.testing.assert_allclose(spec.direction, np.asarray(want["direction"]) / np.linalg.norm(want["direction"]))
            for t in np.linspace(0.0, sc.duration, 37):
                assert abs(spec.profile(t) - _profile_reference(want, t)) < 1e-12, (f.name, spec.number, t)


def test_output_times_run_from_zero_to_duration_inclusive():
    sc = scenario_from_text("[simulation]\nduration = 1.0\noutput_step = 0.3\n")
    np.testing.assert_allclose(sc.output_times, [0, 0.3, 0.6, 0.9, 1.0])
    sc = scenario_from_text("[simulation]\nduration = 1.0\noutput_step = 0.1\n")
    assert len(sc.output_times) == 11 and sc.output_times[-1] == 1.0


def test_quaternion_close_to_unit_is_normalised():
    sc = scenario_from_text("[initial]\nquaternion = [0.7071, 0, 0, 0.7071]\n")
    assert np.linalg.norm(sc.initial["quaternion"]) == pytest.approx(1.0, abs=1e-15)


@pytest.mark.parametrize("text, fragment", [
    ("[simulation]\nfoo = 1\n", "[simulation].foo: unknown key"),
    ("[initial]\nomgea = [0, 0, 0]\n", "[initial].omgea: unknown key"),
    ("[output]\nx = 1\n", "output: unknown table"),
    ("[[input]]\nwheel = 0\naxis = \"spin\"\nkind = \"torque\"\nvalue = 1\ncolour = 2\n",
     "[[input]] #1 .colour: unknown key"),
    ("[simulation]\nrtol = \"tight\"\n", "[simulation].rtol: expected a number"),
    ("[simulation]\nduration = -1.0\n", "[simulation].duration: -1.0 must be greater than 0"),
    ("[simulation]\nintegrator = \"Euler\"\n", "[simulation].integrator: 'Euler' is not one of"),
    ("[simulation]\nhypotheses = \"stiff\"\n", "[simulation].hypotheses: 'stiff' is not one of"),
    ("[initial]\nomega = [0, 0]\n", "[initial].omega: length 2, expected 3"),
    ("[initial]\nomega = [0, \"a\", 0]\n", "[initial].omega[1]: expected a number"),
    ("[initial]\nomega = 0.1\n", "[initial].omega: expected an array"),
    ("[initial]\nquaternion = [1, 1, 0, 0]\n", "[initial].quaternion: norm 1.41421"),
    ("[simulation]\nduration = inf\n", "[simulation].duration: inf is not finite"),
    ("[input]\nwheel = 0\n", "input: expected an array of tables"),
    ("[[input]]\nwheel = 0\nload = \"force\"\nvalue = 1\n", "[[input]] #1: give exactly one of"),
    ("[[input]]\nwheel = 0\naxis = \"spin\"\nvalue = 1\n", "[[input]] #1: missing key 'kind'"),
    ("[[input]]\nwheel = 1.5\naxis = \"spin\"\nkind = \"torque\"\nvalue = 1\n",
     "[[input]] #1 .wheel: expected an integer"),
    ("[[input]]\nload = \"force\"\nvalue = 1\n", "[[input]] #1: missing key 'direction'"),
    ("[[input]]\nload = \"modal\"\nmode = 0\nprofile = \"step\"\nafter = 1\n",
     "[[input]] #1: missing key 'time' (needed by the step profile)"),
    ("[[input]]\nload = \"modal\"\nmode = 0\nvalue = 1\ntime = 2\n",
     "[[input]] #1 .time: not used by a load input with the constant profile"),
    ("[[input]]\nload = \"modal\"\nmode = 0\ndirection = [1, 0, 0]\nvalue = 1\n",
     "[[input]] #1 .direction: not used"),
    ("[[input]]\nload = \"torque\"\ndirection = [0, 0, 1]\nprofile = \"ramp\"\nstart = 2\nend = 1\nafter = 1\n",
     "[[input]] #1 .end: 1.0 must be greater than start = 2.0"),
    ("[[input]]\nload = \"torque\"\ndirection = [0, 0, 1]\nprofile = \"table\"\ntimes = [0, 2, 1]\nvalues = [0, 1, 0]\n",
     "[[input]] #1 .times: decreasing"),
    ("[[input]]\nload = \"torque\"\ndirection = [0, 0, 1]\nprofile = \"table\"\ntimes = [0, 1]\nvalues = [0, 1, 0]\n",
     "[[input]] #1 .values: length 3, but times has length 2"),
    ("[simulation]\nduration = 1\noutput_step = 2\n", "[simulation].output_step: 2.0 is longer than duration"),
    ("[simulation\n", "not valid TOML"),
])
def test_malformed_scenario_is_a_one_line_error_naming_the_key(text, fragment):
    msg = error(text)
    assert msg.startswith("s.toml: ")
    assert fragment in msg


WHEEL = "[[input]]\nwheel = {j}\naxis = \"{axis}\"\nkind = \"torque\"\nvalue = 1.0\n"


@pytest.mark.parametrize("text, fragment", [
    ("[initial]\neps = [0, 0, 0]\n", "[initial].eps: length 3, but the model has N = 4 modes"),
    ("[initial]\neps_dot = [0, 0, 0, 0, 0]\n", "[initial].eps_dot: length 5, but the model has N = 4 modes"),
    ("[initial]\nwheel_speed = [1, 2]\n", "[initial].wheel_speed: length 2, but the model has K = 4 wheels"),
    ("[[input]]\nload = \"force\"\ndirection = [1, 0, 0]\nvalue = 1\n" + WHEEL.format(j=5, axis="spin"),
     "[[input]] #2 .wheel: 5 out of range 0..3"),
    ("[[input]]\nload = \"modal\"\nmode = 4\nvalue = 1\n", "[[input]] #1 .mode: 4 out of range 0..3"),
    (WHEEL.format(j=1, axis="gimbal") * 2, "[[input]] #2: wheel 1 gimbal is already driven by [[input]] #1"),
])
def test_scenario_that_does_not_fit_the_model_names_the_key(text, fragment):
    msg = error(text, model())
    assert msg.startswith("s.toml: ") and fragment in msg


def test_wheel_input_on_a_model_without_wheels_says_so():
    assert "has no wheels" in error(WHEEL.format(j=0, axis="spin"), model(K=0))


def test_reaction_wheel_gimbal_and_cmg_spin_cannot_be_driven():
    m = model(K=2, kinds=("rw", "cmg"))
    assert "reaction wheel" in error(WHEEL.format(j=0, axis="gimbal"), m)
    assert "CMG" in error(WHEEL.format(j=1, axis="spin"), m)
    scenario_from_text(WHEEL.format(j=0, axis="spin") + WHEEL.format(j=1, axis="gimbal")).fitted(m)


def test_truncated_scenario_cuts_eps_and_drops_modal_loads_beyond_n():
    sc = scenario_from_text("[initial]\neps = [1, 2, 3, 4]\n[[input]]\nload = \"modal\"\nmode = 3\nvalue = 1\n"
                            "[[input]]\nload = \"modal\"\nmode = 0\nvalue = 1\n").fitted(model())
    t = sc.truncated(2)
    np.testing.assert_array_equal(t.initial["eps"], [1, 2])
    assert [i.mode for i in t.inputs] == [0]


def test_breakpoints_are_the_profile_kinks_inside_the_run():
    sc = scenario_from_text("[simulation]\nduration = 10\n"
                            "[[input]]\nload = \"torque\"\ndirection = [0, 0, 1]\nprofile = \"step\"\ntime = 3\nafter = 1\n"
                            "[[input]]\nload = \"force\"\ndirection = [0, 0, 1]\nprofile = \"ramp\"\nstart = 0\nend = 12\nafter = 1\n"
                            "[[input]]\nload = \"force\"\ndirection = [1, 0, 0]\nprofile = \"table\"\ntimes = [1, 3, 5]\nvalues = [0, 1, 0]\n")
    np.testing.assert_array_equal(sc.breakpoints(), [1, 3, 5])


# -- profiles -------------------------------------------------------------------
finite = st.floats(-1e3, 1e3, allow_nan=False)


@given(finite, finite, st.floats(0.0, 10.0), st.floats(1e-3, 10.0))
def test_ramp_is_continuous_and_hits_its_end_values(before, after, start, length):
    r = Ramp(start=start, end=start + length, after=after, before=before)
    assert r(start) == before and r(start + length) == after
    mid = r(start + length / 2)
    assert mid == pytest.approx((before + after) / 2, abs=1e-9 * (1 + abs(before) + abs(after)))


@given(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=2, max_size=8))
def test_table_passes_through_its_points_and_holds_outside(values):
    times = tuple(float(i) for i in range(len(values)))
    tab = Table(times, tuple(values))
    for t, v in zip(times, values):
        assert tab(t) == v
    assert tab(-5.0) == values[0] and tab(len(values) + 5.0) == values[-1]


def test_table_time_given_twice_is_a_jump():
    tab = Table((0.0, 5.0, 5.0, 10.0), (1.0, 1.0, -1.0, -1.0))
    assert (tab(4.999), tab(5.0), tab(7.0), tab(-1.0), tab(11.0)) == (1.0, -1.0, -1.0, 1.0, -1.0)
    assert Table((0.0, 2.0), (0.0, 4.0))(0.5) == 1.0


def test_step_switches_at_its_time():
    s = Step(time=2.0, after=3.0, before=-1.0)
    assert (s(1.999), s(2.0), s(5.0)) == (-1.0, 3.0, 3.0)


@settings(max_examples=50)
@given(finite, st.floats(0.01, 10.0), st.floats(-math.pi, math.pi))
def test_sine_has_period_one_over_frequency(a, f, phase):
    s = Sine(amplitude=a, frequency=f, phase=phase, offset=1.0)
    assert s(0.3 + 1.0 / f) == pytest.approx(s(0.3), abs=1e-9 * (1 + abs(a)))
    assert s(0.0) == pytest.approx(1.0 + a * math.sin(phase))


def test_schema_is_valid_json_schema_free_of_unknown_sections():
    raw = json.loads(schema_text("scenario-v1.json"))
    assert raw["format"] == "fe2flex-scenario" and raw["format_version"] == "1.0"
    assert [s["name"] for s in raw["sections"]] == ["simulation", "initial", "input", "controller"]
    names = {k["name"] for k in raw["sections"][2]["keys"]}
    for p in raw["sections"][2]["profiles"]:
        assert set(p["required"]) | set(p["optional"]) <= names
    # every key a target or profile mentions is declared
    for t in raw["sections"][2]["targets"]:
        assert set(t["required"]) <= names


def test_parse_scenario_accepts_a_dict():
    sc = parse_scenario({"simulation": {"duration": 2.0}, "initial": {"omega": [0.0, 0.1, 0]}})
    assert sc.duration == 2.0 and sc.initial["omega"][1] == 0.1


def test_prose_document_holds_the_key_tables_generated_from_the_schema():
    from fe2flex.simulation.scenario import key_tables
    assert key_tables() in schema_text("scenario.md")
