"""`fe2flex build`: a FlexModel from invariants written by hand in TOML.

The keys, types, shapes and units are those of schemas/build-spec-v1.json, which
this parser reads; an unknown key, a wrong type or a wrong length is a SpecError
naming the key. Pure: the TOML text comes in, a FlexModel goes out.
"""
from __future__ import annotations

import json

import numpy as np

from ..physics_checks import physics_problems
from ..errors import ModelError, SpecError
from ..model import FlexModel, WheelCluster
from .key_table import array, boolean, check_keys, check_table, key_at, number, parse_toml, string, table_at
from .schema import model_arrays, schema_text


def _spec() -> dict:
    return json.loads(schema_text("build-spec-v1.json"))["sections"]


def _where(section: str, key: str, index: int | None = None) -> str:
    return key_at(table_at(section, index), key)


def _typed(v, kspec, where, symbols):
    t = kspec["type"]
    if t == "string":
        return string(v, where, SpecError, kspec.get("choices"))
    if t == "bool":
        return boolean(v, where)
    if t == "number":
        return number(v, where)
    if t == "number_or_array":
        if not isinstance(v, list):
            return number(v, where)
        if "alt_shape" in kspec and v and isinstance(v[0], list):
            return array(v, where, kspec["alt_shape"], symbols)
        return array(v, where, kspec["shape"], symbols)
    return array(v, where, kspec["shape"], symbols)


def _section(table, spec, name, symbols, index=None) -> dict:
    at = table_at(name, index)
    check_table(table, at)
    check_keys(table, spec["keys"], at, nested=("structure", "modes", "wheel") if name == "" else ())
    out = {}
    for key, ks in spec["keys"].items():
        if key in table:
            out[key] = _typed(table[key], ks, _where(name, key, index), symbols)
        elif ks.get("required"):
            raise SpecError(f"{_where(name, key, index)}: missing required key")
        elif "default" in ks:
            out[key] = ks["default"]
    return out


def _unit(v, where) -> np.ndarray:
    n = np.linalg.norm(v)
    if n == 0:
        raise SpecError(f"{where}: zero vector, expected a direction")
    return np.asarray(v, dtype=float) / n


def _wheels(tables: list, spec: dict, symbols) -> WheelCluster:
    if not isinstance(tables, list):
        raise SpecError("wheel: expected an array of tables [[wheel]]")
    rows = []
    for j, t in enumerate(tables):
        w = _section(t, spec, "wheel", symbols, index=j)
        s = _unit(w["spin_axis"], _where("wheel", "spin_axis", j))
        if "gimbal_axis" in w:
            g = _unit(w["gimbal_axis"], _where("wheel", "gimbal_axis", j))
        elif w["kind"] == "rw":
            # any axis orthogonal to spin: a reaction wheel's gimbal is locked
            trial = np.eye(3)[int(np.argmin(np.abs(s)))]
            g = _unit(trial - (trial @ s) * s, "")
        else:
            raise SpecError(f"{_where('wheel', 'gimbal_axis', j)}: required for kind {w['kind']!r}")
        d = float(g @ s)
        if abs(d) > 1e-6:
            raise SpecError(f"[[wheel]] #{j + 1}: gimbal_axis . spin_axis = {d:.3g}, expected 0")
        s = _unit(s - d * g, "")  # remove the round-off of hand-typed decimals
        Iws = w["Iws"]
        rows.append(dict(kind=w["kind"], position=w["position"], gimbal_axis=g, spin_axis=s,
                         mass=w["mass"], Iws=Iws, Ys=w.get("Ys", Iws), Yt=w.get("Yt", Iws / 2),
                         Yg=w.get("Yg", Iws / 2)))
    if not rows:
        return WheelCluster.empty()
    col = lambda k: np.array([r[k] for r in rows], dtype=float)  # noqa: E731
    return WheelCluster(col("position"), col("gimbal_axis"), col("spin_axis"), col("mass"), col("Yg"),
                        col("Ys"), col("Yt"), col("Iws"), tuple(r["kind"] for r in rows))


def _named(parse):
    """``parse(text, name)`` whose every SpecError starts with ``name`` (the file):
    the key tables name the place in the file, this names the file."""
    def named(text: str, name: str = parse.__defaults__[0]):
        try:
            return parse(text, name)
        except SpecError as e:
            if str(e).startswith(f"{name}: "):
                raise
            raise SpecError(f"{name}: {e}") from None
    named.__doc__, named.__name__ = parse.__doc__, parse.__name__
    return named


@_named
def wheels_from_spec(text: str, name: str = "wheels") -> WheelCluster:
    """The [[wheel]] tables of a TOML ``text`` (the keys of a build spec's
    [[wheel]]; nothing else is allowed) as a WheelCluster."""
    doc = parse_toml(text, name)
    extra = [k for k in doc if k != "wheel"]
    if extra:
        raise SpecError(f"{name}: unknown key {extra[0]!r}; a wheel file holds only [[wheel]] tables")
    wheels = _wheels(doc.get("wheel", []), _spec()["wheel"], {})
    if wheels.count == 0:
        raise SpecError(f"{name}: no [[wheel]] tables")
    return wheels


@_named
def model_from_spec(text: str, name: str = "spec") -> FlexModel:
    """Parse the TOML ``text`` (a build spec) into a FlexModel; ``name`` is used in messages."""
    doc = parse_toml(text, name)
    spec = _spec()
    symbols: dict = {}
    top = _section(doc, spec[""], "", symbols)
    if "structure" not in doc:
        raise SpecError(f"{name}: missing required table [structure]")
    st = _section(doc["structure"], spec["structure"], "structure", symbols)
    md = _section(doc.get("modes", {}), spec["modes"], "modes", symbols)
    wheels = _wheels(doc.get("wheel", []), spec["wheel"], symbols)

    M = st["mass"]
    if not M > 0:
        raise SpecError(f"[structure].mass: {M} kg, expected > 0")
    if ("first_moment" in st) and ("centre_of_mass" in st):
        raise SpecError("[structure]: give first_moment or centre_of_mass, not both")
    c0 = st["first_moment"] if "first_moment" in st else M * st.get("centre_of_mass", np.zeros(3))
    if ("inertia" in st) == ("inertia_about_com" in st):
        raise SpecError("[structure]: give exactly one of inertia (about O) and inertia_about_com")
    if "inertia" in st:
        J = st["inertia"]
    else:
        d = c0 / M
        J = st["inertia_about_com"] + M * (d @ d * np.eye(3) - np.outer(d, d))

    if "frequency" in md and "angular_frequency" in md:
        raise SpecError("[modes]: give frequency (Hz) or angular_frequency (rad/s), not both")
    if "frequency" in md:
        f = md["frequency"]
    elif "angular_frequency" in md:
        f = md["angular_frequency"] / (2 * np.pi)
    else:
        if any(k in md for k in ("L", "S", "G", "P", "H")):
            raise SpecError("[modes]: frequency (or angular_frequency) is required when modes are given")
        f = np.zeros(0)
    N = f.shape[0]
    symbols.setdefault("N", N)
    if np.any(f < 0):
        raise SpecError("[modes].frequency: negative value")
    mm = md["modal_mass"]
    m = np.diag(np.broadcast_to(mm, (N,))) if np.ndim(mm) < 2 else mm
    zeta = np.broadcast_to(md["damping_ratio"], (N,))
    w = 2 * np.pi * f
    k = np.diag(w ** 2 * np.diag(m))
    c = np.diag(2 * zeta * w * np.diag(m))
    z = np.zeros
    arrays = dict(L=md.get("L", z((N, 3))), S=md.get("S", z((N, 3))), G=md.get("G", z((N, 3, 3))),
                  P=md.get("P", z((N, N, 3))), H=md.get("H", z((N, N, 3, 3))))
    try:
        model = FlexModel(mass=M, first_moment=c0, inertia=J, frequency=f, modal_mass=m,
                          modal_stiffness=k, modal_damping=c, source=top["source"] or name, **arrays)
        model = model.with_wheels(wheels, add_point_masses=not st["wheel_masses_included"])
    except ModelError as e:
        raise SpecError(f"{name}: {e}") from None
    if N and np.any(np.abs(m - np.diag(np.diag(m))) > 0):
        # non-diagonal modal mass: stiffness from frequencies is ambiguous
        raise SpecError("[modes].modal_mass: a full (non-diagonal) modal mass needs a stiffness matrix, "
                        "which build specs do not take; give the diagonal")
    problems = physics_problems(model_arrays(model))
    if problems:
        raise SpecError(f"{name}: {problems[0]}")
    return model

