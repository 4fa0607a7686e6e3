"""Time profiles u(t) of the scenario inputs (schemas/scenario.md, "Profiles").

Each profile is a small frozen dataclass: calling it at a time t (s) gives u(t) in
the input's own unit (N m, rad/s^2, N); ``breakpoints`` lists the times where u or
its slope jumps, so the run loop can restart the integrator there instead of
letting the step control stumble over the kink.

For the compiled integrator loop (fe2flex.simulation.compiled) a profile is also
numbers: ``code`` (its kind: CONSTANT, STEP, RAMP, SINE, TABLE) and
``parameters()``, the floats that kind's formula reads, in the order
compiled.profile_value reads them (a table's are its times then its values).
"""
from __future__ import annotations

import bisect
import math
from dataclasses import astuple, dataclass
from typing import ClassVar

#: kind codes of the compiled encoding (compiled.profile_value switches on them)
CONSTANT, STEP, RAMP, SINE, TABLE = range(5)


class _Profile:
    code: ClassVar[int]

    def parameters(self) -> tuple[float, ...]:
        """The fields in declaration order, as floats (the compiled encoding)."""
        return tuple(float(x) for x in astuple(self))


@dataclass(frozen=True)
class Constant(_Profile):
    """u = value."""

    code: ClassVar[int] = CONSTANT
    value: float

    def __call__(self, t: float) -> float:
        return self.value

    def breakpoints(self) -> tuple[float, ...]:
        return ()


@dataclass(frozen=True)
class Step(_Profile):
    """u = before for t < time, after from time on."""

    code: ClassVar[int] = STEP
    time: float
    after: float
    before: float = 0.0

    def __call__(self, t: float) -> float:
        return self.after if t >= self.time else self.before

    def breakpoints(self) -> tuple[float, ...]:
        return (self.time,)


@dataclass(frozen=True)
class Ramp(_Profile):
    """u = before until start, linear to after at end, after from then on."""

    code: ClassVar[int] = RAMP
    start: float
    end: float
    after: float
    before: float = 0.0

    def __call__(self, t: float) -> float:
        if t <= self.start:
            return self.before
        if t >= self.end:
            return self.after
        return self.before + (self.after - self.before) * (t - self.start) / (self.end - self.start)

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.end)


@dataclass(frozen=True)
class Sine(_Profile):
    """u = offset + amplitude sin(2 pi frequency t + phase); frequency in Hz."""

    code: ClassVar[int] = SINE
    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0

    def __call__(self, t: float) -> float:
        return self.offset + self.amplitude * math.sin(2.0 * math.pi * self.frequency * t + self.phase)

    def breakpoints(self) -> tuple[float, ...]:
        return ()


@dataclass(frozen=True)
class Table(_Profile):
    """Piecewise linear through (times, values), held at the end values outside.
    times are non-decreasing; a time given twice is a jump, the later value
    holding from that time on."""

    code: ClassVar[int] = TABLE
    times: tuple[float, ...]
    values: tuple[float, ...]

    def __call__(self, t: float) -> float:
        ts, vs = self.times, self.values
        i = bisect.bisect_right(ts, t) - 1      # last breakpoint <= t (the later of a pair)
        if i < 0:
            return vs[0]
        if i >= len(ts) - 1:
            return vs[-1]
        return vs[i] + (vs[i + 1] - vs[i]) * (t - ts[i]) / (ts[i + 1] - ts[i])

    def breakpoints(self) -> tuple[float, ...]:
        return tuple(self.times)

    def parameters(self) -> tuple[float, ...]:
        return tuple(float(x) for x in self.times + self.values)


PROFILES = {"constant": Constant, "step": Step, "ramp": Ramp, "sine": Sine, "table": Table}
