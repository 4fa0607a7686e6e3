"""The sweep spec: a TOML file checked against schemas/sweep-v1.json by the one
key-table validator (fe2flex.formats.key_table), and the plan it makes: the base
model and scenario, the parameters, every sample's values (each sample checked
for physics before any run), the metrics and histories kept.

    plan = load_plan("study.toml")        # SpecError, one line, on anything wrong
    plan.values                           # (runs, P) the samples
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import Fe2flexError, SpecError
from ..formats import key_table
from ..formats.schema import schema_text
from .paths import Parameter, expand
from .sampling import Distribution, grid_size, sample

SCHEMA_FILE = "sweep-v1.json"
FORMAT_VERSION = "1.0"
#: histories by name: the element count of one sample ("3", "4", "N", "K" or scalar)
HISTORY_SHAPES = {"position": 3, "velocity": 3, "quaternion": 4, "omega": 3, "eps": "N", "eps_dot": "N",
                  "gimbal_angle": "K", "gimbal_rate": "K", "wheel_speed": "K", "gimbal_torque": "K",
                  "spin_torque": "K", "energy": None, "work": None, "angular_momentum": 3, "linear_momentum": 3,
                  "kinetic_energy": None}
DEFAULT_CLOSED_LOOP = ("control.final_pointing_error", "control.peak_tracking_error", "control.settling_time",
                       "control.peak_rate", "control.peak_modal_amplitude", "control.saturated_samples.gimbal_rate",
                       "control.saturated_samples.wheel_torque", "control.saturated_samples.wheel_speed")
DEFAULT_OPEN_LOOP = ("manoeuvre.rotation_angle", "manoeuvre.final_rate", "manoeuvre.peak_rate",
                     "manoeuvre.peak_modal_amplitude.value")
DEFAULT_DRIFTS = ("checks.angular_momentum.drift", "checks.linear_momentum.drift", "checks.energy.drift")


@lru_cache(maxsize=None)
def _schema() -> dict:
    return json.loads(schema_text(SCHEMA_FILE))


@dataclass(frozen=True)
class Metric:
    """A kept figure of a run: name (its path in the run report), units, worse
    ("larger" or "smaller": which way a run is worse), description."""

    name: str
    units: str
    worse: str
    description: str


@lru_cache(maxsize=None)
def known_metrics() -> dict[str, Metric]:
    """The metrics table of schemas/sweep-v1.json, by name."""
    table = next(t for t in _schema()["tables"] if t.get("key") == "metrics")
    return {r[0]: Metric(*r) for r in table["rows"]}


@dataclass(frozen=True)
class Dispersion:
    number: int            # 1-based, file order
    parameter: str
    distribution: Distribution

    @property
    def where(self) -> str:
        return f"[[dispersion]] #{self.number}"


@dataclass(frozen=True)
class SweepSpec:
    """A parsed spec: source (its path), text, the model and scenario paths
    (absolute), sampling, runs (None for a grid), seed, dispersions, metrics
    (None: the defaults), histories, history_step (None: output_step), batch."""

    source: str
    text: str
    model: Path
    scenario: Path | None
    sampling: str
    runs: int | None
    seed: int
    dispersions: tuple
    metrics: tuple | None
    histories: tuple
    history_step: float | None
    batch: int


def _typed(v, ks: dict, where: str):
    t = ks["type"]
    if t == "string":
        return key_table.string(v, where, SpecError, ks.get("choices"))
    if t == "integer":
        return key_table.integer(v, where, SpecError)
    if t == "number":
        return key_table.number(v, where, SpecError, ks.get("units", ""))
    if t == "array":
        return key_table.vector(v, where, SpecError, min_length=1)
    if not isinstance(v, list):
        raise SpecError(f"{where}: expected an array of strings, got {type(v).__name__} {v!r}")
    return tuple(key_table.string(x, f"{where}[{i}]", SpecError, ks.get("choices")) for i, x in enumerate(v))


def _section(raw, name: str, index: int | None = None) -> dict:
    spec = _schema()["sections"][name]
    at = key_table.table_at(name, index)
    key_table.check_table(raw, at, SpecError)
    key_table.check_keys(raw, spec["keys"], at, SpecError)
    out = {}
    for key, ks in spec["keys"].items():
        where = key_table.key_at(at, key)
        if key in raw:
            out[key] = _typed(raw[key], ks, where)
        elif ks.get("required"):
            raise SpecError(f"{where}: missing required key")
        elif "default" in ks:
            out[key] = ks["default"]
    return out


def _distribution(d: dict, where: str) -> Distribution:
    kind = d["distribution"]
    needed = Distribution.KEYS[kind]
    for k in ("mean", "sigma", "low", "high", "values", "count"):
        if k in d and k not in needed:
            raise SpecError(f"{where} .{k}: not used by a {kind} distribution (it takes {', '.join(needed)})")
    for k in needed:
        if k not in d:
            raise SpecError(f"{where}: missing key '{k}' (needed by a {kind} distribution)")
    if "sigma" in d:
        key_table.bounded(d["sigma"], f"{where} .sigma", SpecError, exclusive_minimum=0)
    if kind in ("uniform", "truncated-normal") and not d["high"] > d["low"]:
        raise SpecError(f"{where} .high: {d['high']} must be greater than low = {d['low']}")
    if kind in ("grid", "integers") and not d["high"] >= d["low"]:
        raise SpecError(f"{where} .high: {d['high']} is below low = {d['low']}")
    if kind == "integers":
        for k in ("low", "high"):
            if d[k] != int(d[k]):
                raise SpecError(f"{where} .{k}: {d[k]} is not an integer")
    if "count" in d:
        key_table.bounded(d["count"], f"{where} .count", SpecError, minimum=1)
    values = tuple(float(x) for x in d["values"]) if "values" in d else None
    return Distribution(kind, d.get("mean"), d.get("sigma"), d.get("low"), d.get("high"), values, d.get("count"))


def parse_spec(text: str, source: str = "sweep spec", folder: Path | None = None) -> SweepSpec:
    """A SweepSpec from the TOML ``text``; paths resolved against ``folder``."""
    try:
        return _parse(text, source, Path(folder) if folder is not None else Path.cwd())
    except SpecError as e:
        raise SpecError(f"{source}: {e}") from None


def _parse(text: str, source: str, folder: Path) -> SweepSpec:
    doc = key_table.parse_toml(text, "spec", SpecError)
    sections = _schema()["sections"]
    for k in doc:
        if k not in sections:
            raise SpecError(f"{k}: unknown table (known: {', '.join(sections)})")
    if "sweep" not in doc:
        raise SpecError("missing required table [sweep]")
    sw = _section(doc["sweep"], "sweep")
    raw_disp = doc.get("dispersion", [])
    if not isinstance(raw_disp, list):
        raise SpecError("dispersion: expected an array of tables, written [[dispersion]]")
    disps = []
    for n, r in enumerate(raw_disp):
        d = _section(r, "dispersion", n)
        where = key_table.table_at("dispersion", n)
        disps.append(Dispersion(n + 1, d["parameter"], _distribution(d, where)))
    out = _section(doc.get("output", {}), "output")
    ex = _section(doc.get("execution", {}), "execution")
    key_table.bounded(sw["seed"], "[sweep].seed", SpecError, minimum=0)
    key_table.bounded(ex["batch"], "[execution].batch", SpecError, minimum=0)
    runs = sw.get("runs")
    if sw["sampling"] == "grid":
        for d in disps:
            if d.distribution.levels is None:
                raise SpecError(f"{d.where} .distribution: {d.distribution.kind!r}: grid sampling takes list, grid "
                                "and integers distributions only")
    elif runs is None:
        raise SpecError(f"[sweep].runs: missing (required by {sw['sampling']} sampling)")
    if runs is not None:
        key_table.bounded(runs, "[sweep].runs", SpecError, minimum=1)
    if "history_step" in out:
        key_table.bounded(out["history_step"], "[output].history_step", SpecError, exclusive_minimum=0)
    metrics = out.get("metrics")
    if metrics is not None:
        known = known_metrics()
        for i, m in enumerate(metrics):
            if m not in known:
                raise SpecError(f"[output].metrics[{i}]: {m!r} is not a metric (schemas/sweep.md, \"Metrics\")")
        if len(set(metrics)) != len(metrics):
            raise SpecError("[output].metrics: a metric is named twice")
    scenario = (folder / sw["scenario"]).resolve() if "scenario" in sw else None
    return SweepSpec(source, text, (folder / sw["model"]).resolve(), scenario, sw["sampling"], runs, sw["seed"],
                     tuple(disps), metrics, tuple(dict.fromkeys(out["histories"])), out.get("history_step"),
                     ex["batch"])


# -- the plan ---------------------------------------------------------------------------
@dataclass
class Plan:
    """Everything a sweep runs: spec; model (the base FlexModel); scenario (the
    base Scenario) and fitted (it fitted to the model); parameters (P,) and
    values (runs, P); metrics (Metric tuple); histories ((name, units, element
    shape) tuple), history_stride (output samples per history sample) and
    history_times (nh,) s; model_sha256, scenario_text; digest: the hash of what
    decides the results (spec, scenario and model file), for resuming."""

    spec: SweepSpec
    model: object
    scenario: object
    fitted: object
    parameters: tuple
    values: np.ndarray
    metrics: tuple
    histories: tuple
    history_stride: int
    history_times: np.ndarray
    model_sha256: str
    scenario_text: str
    digest: str = field(default="")

    @property
    def runs(self) -> int:
        return self.values.shape[0]

    @property
    def closed_loop(self) -> bool:
        return self.scenario.controller is not None


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def load_model(path: Path):
    """The base model: a build spec (.toml) or a model file, which must pass
    `fe2flex validate` (its dynamics would not mean anything otherwise)."""
    if not path.is_file():
        raise SpecError(f"[sweep].model: {path}: no such file")
    if path.suffix.lower() == ".toml":
        from ..formats.build_spec import model_from_spec
        return model_from_spec(path.read_text(encoding="utf-8"), name=str(path))
    from .. import load
    from ..h5.validate import validate_file
    problems = validate_file(path)
    if problems:
        raise SpecError(f"[sweep].model: {path}: fails `fe2flex validate`: {problems[0]}")
    return load(path)


def _scenario(spec: SweepSpec):
    from ..errors import ScenarioError
    from ..simulation.scenario import default_scenario, scenario_from_text
    if spec.scenario is None:
        return default_scenario(), ""
    if not spec.scenario.is_file():
        raise SpecError(f"[sweep].scenario: {spec.scenario}: no such file")
    # read once: the scenario and the text the results file keeps of it (load_scenario's steps)
    text = key_table.read_text(spec.scenario, "scenario file", ScenarioError)
    return scenario_from_text(text, source=str(spec.scenario)), text


def _histories(spec: SweepSpec, model, fitted) -> tuple[tuple, int, np.ndarray]:
    from ..formats.schema import file_spec
    units = {d.attribute: d.units for d in file_spec("states-v1.json").datasets}
    sizes = {"N": model.n_modes, "K": model.n_wheels}
    out = tuple((h, units[h], () if HISTORY_SHAPES[h] is None else (sizes.get(HISTORY_SHAPES[h], HISTORY_SHAPES[h]),))
                for h in spec.histories)
    step = spec.history_step or fitted.output_step
    stride = int(round(step / fitted.output_step))
    if stride < 1 or abs(stride * fitted.output_step - step) > 1e-9 * step:
        raise SpecError(f"[output].history_step: {step:g} s is not a whole multiple of the scenario's "
                        f"output_step = {fitted.output_step:g} s")
    return out, stride, fitted.output_times[::stride]


def _metrics(spec: SweepSpec, closed_loop: bool) -> tuple:
    known = known_metrics()
    names = spec.metrics if spec.metrics is not None else (
        (DEFAULT_CLOSED_LOOP if closed_loop else DEFAULT_OPEN_LOOP) + DEFAULT_DRIFTS)
    if not closed_loop:
        for i, m in enumerate(names):
            if m.startswith("control."):
                raise SpecError(f"[output].metrics[{i}]: {m!r}: the scenario has no [controller] table (an "
                                "open-loop run reports no control figures)")
    return tuple(known[m] for m in names)


def make_plan(spec: SweepSpec) -> Plan:
    """The Plan of ``spec``: model and scenario loaded, parameters expanded,
    samples drawn and each one checked (sample_problem); SpecError (one line,
    naming the spec) on the first problem, before anything runs."""
    try:
        return _plan(spec)
    except Fe2flexError as e:
        raise SpecError(f"{spec.source}: {e}") from None


def _plan(spec: SweepSpec) -> Plan:
    model = load_model(spec.model)
    scenario, scenario_text = _scenario(spec)
    fitted = scenario.fitted(model)
    params: list[Parameter] = []
    dists = []
    seen = {}
    for d in spec.dispersions:
        for p in expand(d.parameter, f"{d.where} .parameter", model, fitted):
            if p.name in seen:
                raise SpecError(f"{d.where} .parameter: {p.name} is already dispersed by [[dispersion]] #{seen[p.name]}")
            if p.integer and d.distribution.kind not in ("list", "integers"):
                raise SpecError(f"{d.where} .distribution: {p.name} is an integer: give a list of integers or the "
                                "integers distribution")
            if p.integer and d.distribution.kind == "list" and any(v != int(v) for v in d.distribution.values):
                raise SpecError(f"{d.where} .values: {p.name} is an integer, but the list has a fraction")
            seen[p.name] = d.number
            params.append(p)
            dists.append(d.distribution)
    if spec.sampling == "grid":
        n = grid_size(dists)
        if spec.runs is not None and spec.runs != n:
            raise SpecError(f"[sweep].runs: {spec.runs}, but the grid has {n} combinations")
        if n > 10_000_000:
            raise SpecError(f"[sweep]: the grid has {n:.3g} combinations, more than a sweep should hold")
    values = sample(spec.sampling, dists, spec.runs, spec.seed)
    histories, stride, times = _histories(spec, model, fitted)
    plan = Plan(spec, model, scenario, fitted, tuple(params), values, _metrics(spec, scenario.controller is not None),
                histories, stride, times, file_sha256(spec.model), scenario_text)
    plan.digest = hashlib.sha256(json.dumps([FORMAT_VERSION, spec.text, scenario_text, plan.model_sha256])
                                 .encode("utf-8")).hexdigest()
    for k in range(plan.runs):
        bad = sample_problem(plan, k)
        if bad:
            raise SpecError(bad)
    return plan


def sample_values_text(plan: Plan, k: int) -> str:
    return ", ".join(f"{p.name} = {v:.6g}" for p, v in zip(plan.parameters, plan.values[k]))


def sample_problem(plan: Plan, k: int) -> str | None:
    """What is wrong with sample ``k`` (its model against the physics checks,
    its scenario against the scenario parser), or None."""
    from .dispersions import model_problems
    model_params = any(p.group in ("structure", "modes", "wheels") for p in plan.parameters)
    scenario_params = any(p.group in ("initial", "controller") for p in plan.parameters)
    try:
        model, _ = sample_case(plan, k) if (model_params or scenario_params) else (plan.model, None)
    except Fe2flexError as e:
        return f"run {k} ({sample_values_text(plan, k)}): {e}"
    if model_params:
        problems = model_problems(model)
        if problems:
            return f"run {k} ({sample_values_text(plan, k)}): the dispersed model is not physical: {problems[0]}"
    return None


def sample_case(plan: Plan, k: int):
    """(model, scenario) of run ``k`` (dispersions.dispersed_case), the scenario
    checked against the model."""
    from .dispersions import dispersed_case
    model, sc = dispersed_case(plan.model, plan.scenario, plan.fitted, plan.parameters, plan.values[k])
    sc.fitted(model)
    return model, sc


def load_plan(path) -> Plan:
    """The Plan of the spec file at ``path``."""
    p = Path(path)
    text = key_table.read_text(p, "sweep spec (TOML)", SpecError)
    return make_plan(parse_spec(text, source=str(p), folder=p.resolve().parent))
