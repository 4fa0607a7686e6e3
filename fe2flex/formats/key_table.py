"""The one validator of the key tables of every TOML fe2flex reads (build spec,
wheel file, scenario): where a key sits, unknown keys, and typed values.

Each problem is one line that starts with the key's place, in the file's own
syntax: ``[modes].frequncy: unknown key (did you mean 'frequency'?); known keys:
...``, ``[[input]] #2 .wheel: expected an integer, got str 'a'``. The error class
is the caller's (SpecError for a build spec, ScenarioError for a scenario), so
each file keeps its own exception while the messages are the same.
"""
from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Iterable

import numpy as np

from ..errors import SpecError


def table_at(section: str, index: int | None = None) -> str:
    """The place of a table: "" (top level), "[structure]", "[[wheel]] #2" (index 0-based)."""
    if not section:
        return ""
    return f"[[{section}]] #{index + 1}" if index is not None else f"[{section}]"


def key_at(table: str, key: str) -> str:
    """The place of ``key`` in the table at ``table``: "source", "[modes].L",
    "[[input]] #2 .wheel" (a space before the dot after an array-of-tables number)."""
    if not table:
        return key
    return f"{table} .{key}" if table[-1].isdigit() else f"{table}.{key}"


def read_text(path, what: str, error: type = SpecError) -> str:
    """The UTF-8 text of the file ``path``; a missing, unreadable or non-text file
    is one ``error`` naming the file and ``what`` it should be ("scenario file",
    "sweep spec", "build spec (TOML)")."""
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{p}: no such {what}") from None
    except IsADirectoryError:
        raise error(f"{p}: is a directory, expected a {what}") from None
    except PermissionError as e:
        raise error(f"{p}: cannot read the {what} ({e.strerror})") from None
    except UnicodeDecodeError as e:
        raise error(f"{p}: not UTF-8 text ({e.reason} at byte {e.start}), expected a {what}") from None


def parse_toml(text: str, name: str, error: type = SpecError) -> dict:
    """``text`` parsed as TOML; ``name`` (a path, or "spec") leads the message."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise error(f"{name}: not valid TOML ({e})") from None


def check_table(raw, at: str, error: type = SpecError) -> dict:
    """``raw`` itself, when it is a table."""
    if not isinstance(raw, dict):
        raise error(f"{at or 'top level'}: expected a table, got {type(raw).__name__}")
    return raw


def check_keys(raw: dict, known: Iterable[str], at: str, error: type = SpecError,
               nested: Iterable[str] = ()) -> None:
    """Every key of the table ``raw`` at ``at`` is one of ``known`` (or a
    ``nested`` sub-table's name): an unknown one is named, with the nearest known
    key when there is one (same letters in another case, or the same first three)."""
    known = list(known)
    for k in raw:
        if k in known or k in nested:
            continue
        close = [a for a in known if a.lower() == k.lower() or a.startswith(k[:3])]
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise error(f"{key_at(at, k)}: unknown key{hint}; known keys: {', '.join(known)}")


def is_number(v) -> bool:
    """An int or float TOML value (a bool is not a number)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def number(v, at: str, error: type = SpecError, units: str = "") -> float:
    """A finite number; ``units`` (e.g. "s") named in the message when given."""
    if not is_number(v):
        u = f" ({units})" if units and units != "1" else ""
        raise error(f"{at}: expected a number{u}, got {type(v).__name__} {v!r}")
    if not math.isfinite(v):
        raise error(f"{at}: {v} is not finite")
    return float(v)


def integer(v, at: str, error: type = SpecError) -> int:
    if not isinstance(v, int) or isinstance(v, bool):
        raise error(f"{at}: expected an integer, got {type(v).__name__} {v!r}")
    return int(v)


def boolean(v, at: str, error: type = SpecError) -> bool:
    if not isinstance(v, bool):
        raise error(f"{at}: expected true or false, got {v!r}")
    return v


def string(v, at: str, error: type = SpecError, choices: Iterable[str] | None = None) -> str:
    """A string, one of ``choices`` when given."""
    if not isinstance(v, str):
        raise error(f"{at}: expected a string, got {type(v).__name__} {v!r}")
    if choices is not None and v not in tuple(choices):
        raise error(f"{at}: {v!r} is not one of {', '.join(choices)}")
    return v


def bounded(v, at: str, error: type = SpecError, minimum=None, exclusive_minimum=None):
    """``v`` itself when it is >= minimum and > exclusive_minimum (each when given)."""
    if minimum is not None and v < minimum:
        raise error(f"{at}: {v} is below the minimum {minimum}")
    if exclusive_minimum is not None and v <= exclusive_minimum:
        raise error(f"{at}: {v} must be greater than {exclusive_minimum}")
    return v


def vector(v, at: str, error: type = SpecError, length: int | None = None, min_length: int = 0,
           units: str = "") -> np.ndarray:
    """A flat list of finite numbers as a float array, each bad element named by
    its index; of ``length`` when given, else at least ``min_length`` long."""
    if not isinstance(v, list):
        what = f"{length} numbers" if length is not None else "numbers"
        u = f" ({units})" if units and units != "1" else ""
        raise error(f"{at}: expected an array of {what}{u}, got {type(v).__name__} {v!r}")
    for i, x in enumerate(v):
        if not is_number(x):
            raise error(f"{at}[{i}]: expected a number, got {type(x).__name__} {x!r}")
        if not math.isfinite(x):
            raise error(f"{at}[{i}]: {x} is not finite")
    if length is not None and len(v) != length:
        raise error(f"{at}: length {len(v)}, expected {length}")
    if len(v) < min_length:
        raise error(f"{at}: length {len(v)}, expected at least {min_length}")
    return np.array(v, dtype=float)


def array(v, at: str, shape: tuple, symbols: dict, error: type = SpecError) -> np.ndarray:
    """A numeric (nested) array of ``shape``, whose entries are numbers or symbol
    names ("N"); a symbol's first use fixes its value in ``symbols``, later uses
    must agree."""
    try:
        a = np.array(v, dtype=float)
    except (ValueError, TypeError):
        raise error(f"{at}: expected a numeric array of shape {shape}, got {v!r:.60}") from None
    want = []
    for ax, s in enumerate(shape):
        if isinstance(s, str):
            if s not in symbols:
                if a.ndim <= ax:
                    raise error(f"{at}: expected {len(shape)} dimensions, got {a.ndim}")
                symbols[s] = a.shape[ax]
            want.append(symbols[s])
        else:
            want.append(s)
    if a.shape != tuple(want):
        raise error(f"{at}: shape {a.shape}, expected {tuple(want)}"
                    + (f" (N = {symbols['N']} modes)" if "N" in shape and "N" in symbols else ""))
    if not np.all(np.isfinite(a)):
        raise error(f"{at}: contains a non-finite value")
    return a
