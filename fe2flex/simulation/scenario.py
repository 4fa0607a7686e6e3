"""The simulation scenario: a TOML file parsed and checked against
schemas/scenario-v1.json (the one source of truth for key names, types, shapes,
units and defaults; schemas/scenario.md is its prose form).

``load_scenario(path)`` / ``parse_scenario(dict)`` check everything that does not
depend on the model; ``Scenario.fitted(model)`` checks lengths (N, K) and indices
against the model and fills the omitted vectors with zeros. Every problem is a
ScenarioError naming the key: ``[initial].eps: length 3, but the model has N = 4
modes``.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import ScenarioError
from ..formats import key_table
from .profiles import PROFILES

SCHEMA_FILE = "scenario-v1.json"
#: a quaternion whose norm is this close to 1 is normalised, otherwise refused
QUATERNION_NORM_TOLERANCE = 1e-3
#: default check thresholds are this multiple of rtol (see schemas/scenario.md, "Checks")
THRESHOLD_PER_RTOL = 1e3


# -- the schema ----------------------------------------------------------------
@dataclass(frozen=True)
class KeySpec:
    name: str
    type: str           # "float" | "int" | "string"
    shape: tuple        # () scalar, (3,), ("N",), ("K",), ("n",)
    units: str
    default: object
    description: str
    enum: tuple | None = None
    minimum: float | None = None
    exclusive_minimum: float | None = None


@dataclass(frozen=True)
class SectionSpec:
    name: str
    kind: str           # "table" | "array_of_tables"
    keys: dict
    targets: tuple = ()
    profiles: tuple = ()


def _schema_text() -> str:
    from ..formats.schema import schema_text
    return schema_text(SCHEMA_FILE)


@lru_cache(maxsize=None)
def scenario_spec() -> dict[str, SectionSpec]:
    """The sections of schemas/scenario-v1.json, by name."""
    raw = json.loads(_schema_text())
    out = {}
    for s in raw["sections"]:
        keys = {k["name"]: KeySpec(k["name"], k["type"], tuple(k["shape"]), k["units"], k.get("default"),
                                   k.get("description", ""), tuple(k["enum"]) if "enum" in k else None,
                                   k.get("minimum"), k.get("exclusive_minimum")) for k in s["keys"]}
        out[s["name"]] = SectionSpec(s["name"], s["kind"], keys, tuple(s.get("targets", ())),
                                     tuple(s.get("profiles", ())))
    return out


def _scalar(where: str, spec: KeySpec, v):
    if spec.type == "string":
        return key_table.string(v, where, ScenarioError, spec.enum)
    if spec.type == "int":
        v = key_table.integer(v, where, ScenarioError)
    else:
        v = key_table.number(v, where, ScenarioError, spec.units)
    return key_table.bounded(v, where, ScenarioError, spec.minimum, spec.exclusive_minimum)


def _value(where: str, spec: KeySpec, v):
    """A checked value: a Python scalar, or a float array for a vector key (its
    symbolic length N, K is checked later by Scenario.fitted)."""
    if not spec.shape:
        return _scalar(where, spec, v)
    n = spec.shape[0]
    return key_table.vector(v, where, ScenarioError, length=n if isinstance(n, int) else None,
                            min_length=2 if n == "n" else 0, units=spec.units)


def _table(where: str, section: SectionSpec, raw) -> dict:
    key_table.check_table(raw, where, ScenarioError)
    key_table.check_keys(raw, section.keys, where, ScenarioError)
    return {k: _value(key_table.key_at(where, k), section.keys[k], v) for k, v in raw.items()}


# -- the parsed scenario ---------------------------------------------------------
@dataclass(frozen=True)
class InputSpec:
    """One [[input]]: number (1-based, file order), target "wheel" or "load";
    for a wheel: wheel (0-based), axis "gimbal"|"spin", kind "torque"|"acceleration";
    for a load: load "force"|"torque"|"modal", direction (3,) (force/torque),
    mode (0-based, modal); profile: a callable u(t) from fe2flex.simulation.profiles;
    units: the unit of u."""

    number: int
    target: str
    profile: object
    units: str
    wheel: int | None = None
    axis: str | None = None
    kind: str | None = None
    load: str | None = None
    direction: np.ndarray | None = None
    mode: int | None = None

    @property
    def where(self) -> str:
        return f"[[input]] #{self.number}"

    def describe(self) -> str:
        if self.target == "wheel":
            return f"wheel {self.wheel} {self.axis} {self.kind} ({self.units})"
        if self.load == "modal":
            return f"modal force on mode {self.mode} ({self.units})"
        return f"{self.load} along {list(self.direction)} ({self.units})"


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario. Times in s; initial: state vectors by their [initial]
    key name (numpy arrays; the N- and K-length ones are None until ``fitted``
    fills them); inputs: InputSpec tuple; source: where it came from."""

    duration: float
    output_step: float
    rtol: float
    atol: float
    integrator: str
    formulation: str
    hypotheses: str
    check_momentum: float
    check_energy: float
    linear_range: float
    max_steps: int
    initial: dict
    inputs: tuple = ()
    source: str = ""
    raw: dict = field(default_factory=dict, compare=False)
    #: the [controller] table with every default filled (None: open loop); see
    #: the [controller] section below and fe2flex.simulation.closed_loop
    controller: dict | None = None

    @property
    def n_output_samples(self) -> float:
        """len(output_times), computed without making them (a float: it may be
        far beyond what fits in memory, or even in an int64)."""
        ratio = self.duration / self.output_step + 1e-9
        if not math.isfinite(ratio):
            return math.inf
        steps = math.floor(ratio)
        return steps + 1 + (self.duration - steps * self.output_step > 1e-9 * self.output_step)

    def memory_needed(self, n_modes: int, n_wheels: int) -> float:
        """Bytes a run of N = ``n_modes``, K = ``n_wheels`` holds at least: the
        Trajectory (time, the state parts, the K gimbal and spin torques, energy,
        kinetic energy, work, H and P: 23 + 2N + 5K floats per sample) and the states
        it is computed from (the StateLayout, 14 + 2N + 3K floats per sample)."""
        per_sample = 8 * ((23 + 2 * n_modes + 5 * n_wheels) + (14 + 2 * n_modes + 3 * n_wheels))
        return self.n_output_samples * per_sample

    @property
    def output_times(self) -> np.ndarray:
        """0, step, 2 step, ... up to duration, and duration itself (s)."""
        n = int(math.floor(self.duration / self.output_step + 1e-9))
        t = np.arange(n + 1) * self.output_step
        if self.duration - t[-1] > 1e-9 * self.output_step:
            t = np.append(t, self.duration)
        t[-1] = self.duration if abs(t[-1] - self.duration) <= 1e-9 * self.output_step else t[-1]
        return t

    def breakpoints(self) -> np.ndarray:
        """Times strictly inside (0, duration) where an input profile jumps or kinks."""
        b = {float(x) for i in self.inputs for x in i.profile.breakpoints()}
        return np.array(sorted(x for x in b if 0.0 < x < self.duration))

    def fitted(self, model) -> "Scenario":
        """This scenario checked against ``model`` (a FlexModel): vector lengths
        and indices; omitted eps, eps_dot and wheel states filled with zeros."""
        try:
            return self._fitted(model)
        except ScenarioError as e:
            raise ScenarioError(f"{self.source}: {e}" if self.source else str(e)) from None

    def _fitted(self, model) -> "Scenario":
        N, K = model.n_modes, model.n_wheels
        self._check_memory(N, K)
        sizes = {"N": (N, f"N = {N} modes"), "K": (K, f"K = {K} wheels")}
        spec = scenario_spec()["initial"]
        initial = {}
        for name, ks in spec.keys.items():
            v = self.initial.get(name)
            sym = ks.shape[0]
            if sym in sizes:
                n, what = sizes[sym]
                if v is None:
                    v = np.zeros(n)
                elif v.shape[0] != n:
                    raise ScenarioError(f"[initial].{name}: length {v.shape[0]}, but the model has {what}")
            initial[name] = v
        driven = {}
        kinds = model.wheels.kind
        for i in self.inputs:
            if i.target == "wheel":
                if not 0 <= i.wheel < K:
                    rng = f"out of range 0..{K - 1}" if K else "but the model has no wheels"
                    raise ScenarioError(f"{i.where} .wheel: {i.wheel} {rng}")
                if i.axis == "gimbal" and kinds[i.wheel] == "rw":
                    raise ScenarioError(f"{i.where} .axis: wheel {i.wheel} is a reaction wheel (kind 'rw'), "
                                        f"its gimbal is locked")
                if i.axis == "spin" and kinds[i.wheel] == "cmg":
                    raise ScenarioError(f"{i.where} .axis: wheel {i.wheel} is a CMG (kind 'cmg'), "
                                        f"its wheel speed is held constant")
                key = (i.wheel, i.axis)
                if key in driven:
                    raise ScenarioError(f"{i.where}: wheel {i.wheel} {i.axis} is already driven by "
                                        f"[[input]] #{driven[key]}")
                driven[key] = i.number
            elif i.load == "modal" and not 0 <= i.mode < N:
                rng = f"out of range 0..{N - 1}" if N else "but the model has no modes"
                raise ScenarioError(f"{i.where} .mode: {i.mode} {rng}")
        return replace(self, initial=initial)

    def _check_memory(self, N: int, K: int) -> None:
        """Refuse, before anything is allocated, a run whose output would not fit
        in this machine's memory (it would end as an out-of-memory error)."""
        need, have = self.memory_needed(N, K), physical_memory()
        if have is not None and need > have:
            raise ScenarioError(
                f"[simulation]: duration = {self.duration:g} s at output_step = {self.output_step:g} s is "
                f"{self.n_output_samples:.4g} output samples; with N = {N} modes and K = {K} wheels the run "
                f"needs at least {_bytes(need)} of memory, more than this machine's {_bytes(have)}: "
                "raise output_step or shorten duration")

    def truncated(self, n: int) -> "Scenario":
        """The scenario for the model's first n modes: eps and eps_dot cut to n,
        modal loads on the modes dropped removed. Call on a fitted scenario."""
        initial = dict(self.initial)
        for name in ("eps", "eps_dot"):
            if initial.get(name) is not None:
                initial[name] = initial[name][:n]
        inputs = tuple(i for i in self.inputs if not (i.load == "modal" and i.mode >= n))
        return replace(self, initial=initial, inputs=inputs)

    def to_dict(self) -> dict:
        """A JSON-ready summary (for the report)."""
        sim = {k: getattr(self, k) for k in scenario_spec()["simulation"].keys}
        ini = {k: (None if v is None else np.asarray(v).tolist()) for k, v in self.initial.items()}
        return {"source": self.source, "simulation": sim, "initial": ini,
                "controller": None if self.controller is None else
                {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.controller.items()},
                "input": [dict(self.raw.get("input", [])[i.number - 1], number=i.number)
                          for i in self.inputs if i.number - 1 < len(self.raw.get("input", []))]}


def _input(number: int, section: SectionSpec, raw) -> InputSpec:
    where = f"[[input]] #{number}"
    vals = _table(where, section, raw)
    targets = {t["name"]: t for t in section.targets}
    present = [t for t in targets if t in vals]
    if len(present) != 1:
        raise ScenarioError(f"{where}: give exactly one of {' or '.join(repr(t) for t in targets)} "
                            f"(found {len(present)})")
    tname = present[0]
    tspec = targets[tname]
    used = set(tspec["required"]) | set(tspec.get("optional", ()))
    for k in tspec["required"]:
        if k not in vals:
            raise ScenarioError(f"{where}: missing key '{k}' (needed by a {tname} input)")
    if tname == "wheel":
        units = tspec["units"][vals["kind"]]
    else:
        sub = tspec["by_value"][vals["load"]]
        used |= set(sub["required"])
        units = sub["units"]
        for k in sub["required"]:
            if k not in vals:
                raise ScenarioError(f"{where}: missing key '{k}' (needed by a {vals['load']} load)")
    pname = vals.get("profile", section.keys["profile"].default)
    pspec = next(p for p in section.profiles if p["name"] == pname)
    used |= {"profile"} | set(pspec["required"]) | set(pspec["optional"])
    for k in pspec["required"]:
        if k not in vals:
            raise ScenarioError(f"{where}: missing key '{k}' (needed by the {pname} profile)")
    for k in vals:
        if k not in used:
            raise ScenarioError(f"{where} .{k}: not used by a {tname} input with the {pname} profile")
    args = {k: vals[k] for k in pspec["required"] + pspec["optional"] if k in vals}
    for k in pspec["optional"]:
        args.setdefault(k, section.keys[k].default)
    if pname == "ramp" and not args["end"] > args["start"]:
        raise ScenarioError(f"{where} .end: {args['end']} must be greater than start = {args['start']}")
    if pname == "table":
        t, v = args["times"], args["values"]
        if len(t) != len(v):
            raise ScenarioError(f"{where} .values: length {len(v)}, but times has length {len(t)}")
        if np.any(np.diff(t) < 0):
            raise ScenarioError(f"{where} .times: decreasing (times must not decrease)")
        args = {"times": tuple(float(x) for x in t), "values": tuple(float(x) for x in v)}
    profile = PROFILES[pname](**args)
    extra = {k: vals[k] for k in ("wheel", "axis", "kind", "load", "direction", "mode") if k in vals}
    return InputSpec(number=number, target=tname, profile=profile, units=units, **extra)


# -- the [controller] table (a closed loop: fe2flex.simulation.closed_loop) ---------
def _controller(section: SectionSpec, data: dict) -> dict | None:
    """The [controller] table checked and with its defaults (None without one).
    What depends on the model (the steering law against the wheels' kinds, the
    axes the controller drives against the [[input]]s) is checked where the loop
    is built."""
    if "controller" not in data:
        return None
    vals = _table("[controller]", section, data["controller"])
    out = {k: vals.get(k, ks.default) for k, ks in section.keys.items()}
    q = out["target"] = np.asarray(out["target"], dtype=float)
    nq = float(np.linalg.norm(q))
    if abs(nq - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise ScenarioError(f"[controller].target: norm {nq:.6g}, expected 1 (within {QUATERNION_NORM_TOLERANCE:g})")
    out["target"] = q / nq
    if (out["slew_rate"] is None) != (out["slew_acceleration"] is None):
        given, missing = ("slew_rate", "slew_acceleration") if out["slew_acceleration"] is None \
            else ("slew_acceleration", "slew_rate")
        raise ScenarioError(f"[controller].{given}: an eigenaxis slew needs {missing} too")
    if (out["kp"] is None) != (out["kd"] is None):
        given, missing = ("kp", "kd") if out["kd"] is None else ("kd", "kp")
        raise ScenarioError(f"[controller].{given}: direct gains need {missing} too")
    if out["ki"] is not None and out["law"] != "pid":
        raise ScenarioError(f"[controller].ki: an integral gain needs law = \"pid\" (law is {out['law']!r})")
    return out


def physical_memory() -> float | None:
    """This machine's physical memory, bytes (None where the OS does not say)."""
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def _bytes(n: float) -> str:
    for unit, size in (("TiB", 2.0 ** 40), ("GiB", 2.0 ** 30), ("MiB", 2.0 ** 20)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


def parse_scenario(data: dict, source: str = "") -> Scenario:
    """A Scenario from a TOML document already parsed into a dict."""
    spec = scenario_spec()
    for k in data:
        if k not in spec:
            raise ScenarioError(f"{k}: unknown table (known: {', '.join(spec)})")
    sim = _table("[simulation]", spec["simulation"], data.get("simulation", {}))
    sim_vals = {k: sim.get(k, ks.default) for k, ks in spec["simulation"].keys.items()}
    for k in ("check_momentum", "check_energy"):
        if sim_vals[k] is None:
            sim_vals[k] = THRESHOLD_PER_RTOL * sim_vals["rtol"]
    if sim_vals["output_step"] > sim_vals["duration"]:
        raise ScenarioError(f"[simulation].output_step: {sim_vals['output_step']} is longer than "
                            f"duration = {sim_vals['duration']}")
    ini = _table("[initial]", spec["initial"], data.get("initial", {}))
    initial = {}
    for k, ks in spec["initial"].keys.items():
        if k in ini:
            initial[k] = ini[k]
        elif isinstance(ks.shape[0], int):
            initial[k] = np.array(ks.default, dtype=float)
        else:
            initial[k] = None
    q = initial["quaternion"]
    nq = float(np.linalg.norm(q))
    if abs(nq - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise ScenarioError(f"[initial].quaternion: norm {nq:.6g}, expected 1 "
                            f"(within {QUATERNION_NORM_TOLERANCE:g})")
    initial["quaternion"] = q / nq
    raw_inputs = data.get("input", [])
    if not isinstance(raw_inputs, list):
        raise ScenarioError("input: expected an array of tables, written [[input]]")
    inputs = tuple(_input(n + 1, spec["input"], r) for n, r in enumerate(raw_inputs))
    return Scenario(**sim_vals, initial=initial, inputs=inputs, source=source, raw=data,
                    controller=_controller(spec["controller"], data))


def load_scenario(path) -> Scenario:
    """Read and check a scenario TOML file (not yet against a model: see Scenario.fitted)."""
    p = Path(path)
    return scenario_from_text(key_table.read_text(p, "scenario file", ScenarioError), source=str(p))


def scenario_from_text(text: str, source: str = "<string>") -> Scenario:
    data = key_table.parse_toml(text, source, ScenarioError)
    try:
        return parse_scenario(data, source=source)
    except ScenarioError as e:
        raise ScenarioError(f"{source}: {e}") from None


def default_scenario() -> Scenario:
    """Every default of the schema: a 10 s free drift from rest."""
    return parse_scenario({}, source="<default: free drift from rest>")


def key_tables() -> str:
    """The key tables of schemas/scenario.md, generated from the schema (a test
    checks the document holds exactly this text, so the two cannot drift apart)."""
    raw = json.loads(_schema_text())
    out = []
    for s in raw["sections"]:
        head = f"[[{s['name']}]]" if s["kind"] == "array_of_tables" else f"[{s['name']}]"
        out += [f"### `{head}`", "", s["description"], "",
                "| key | type | length | units | default | meaning |", "|---|---|---|---|---|---|"]
        for k in s["keys"]:
            length = str(k["shape"][0]) if k["shape"] else "scalar"
            t = k["type"] + (f" ({' / '.join(k['enum'])})" if "enum" in k else "")
            d = "-" if "default" not in k else ("1000 rtol" if k["default"] is None else json.dumps(k["default"]))
            out.append(f"| `{k['name']}` | {t} | {length} | {k['units']} | {d} | {k['description']} |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"
