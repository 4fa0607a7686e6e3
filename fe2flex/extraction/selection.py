"""Which modes go into the model, and their damping: the user's selection by
solver mode number and by frequency, after the rigid-body modes are removed.

A selection that leaves no flexible mode although the input has some would write
a rigid model nobody asked for: it is refused unless ``allow_rigid`` says a rigid
model is wanted.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError


@dataclass
class Selection:
    """index (n,) 0-based positions of the kept modes in the input's order; kept,
    dropped: solver mode numbers kept and left out by the selection (rigid-body
    modes are in neither); warnings."""

    index: np.ndarray
    kept: list = field(default_factory=list)
    dropped: list = field(default_factory=list)
    warnings: list = field(default_factory=list)


def ranges(nums) -> str:
    """[1, 2, 3, 7] -> "1-3,7"."""
    nums = sorted(int(n) for n in nums)
    out, i = [], 0
    while i < len(nums):
        j = i
        while j + 1 < len(nums) and nums[j + 1] == nums[j] + 1:
            j += 1
        out.append(str(nums[i]) if i == j else f"{nums[i]}-{nums[j]}")
        i = j + 1
    return ",".join(out)


def parse_modes(spec) -> list[int] | None:
    """'1-12,15' -> [1, ..., 12, 15] (1-based solver mode numbers); a list passes
    through as ints; None stays None. ParameterError "modes" on a bad part."""
    if spec is None:
        return None
    if not isinstance(spec, str):
        try:
            return [int(x) for x in spec]
        except (TypeError, ValueError):
            raise ParameterError("modes", f"{spec!r}: expected mode numbers or a string like '1-12,15'") from None
    out = []
    for part in spec.replace(" ", "").split(","):
        if not part:
            continue
        a, _, b = part.partition("-")
        try:
            lo, hi = int(a), int(b or a)
        except ValueError:
            raise ParameterError("modes", f"{spec!r}: {part!r} is not a number or a range a-b") from None
        if lo < 1 or hi < lo:
            raise ParameterError("modes", f"{spec!r}: bad range {part!r} (1-based, a <= b)")
        out += list(range(lo, hi + 1))
    return out


def select_modes(numbers, frequency, rigid, modes=None, max_frequency: float | None = None,
                 allow_rigid: bool = False, source: str = "") -> Selection:
    """The modes to keep of those numbered ``numbers`` (N,) at ``frequency`` (N,) Hz,
    the ``rigid`` (N,) ones removed: ``modes`` (see parse_modes) keeps only those
    numbers, ``max_frequency`` (Hz, > 0) only those at or below it. ParameterError
    (named by the keyword at fault) for a mode number not in the input, a bad
    frequency, or a selection that leaves no flexible mode when the input has some
    and ``allow_rigid`` is not set."""
    numbers = np.asarray(numbers)
    frequency = np.asarray(frequency, dtype=float)
    rigid = np.asarray(rigid, dtype=bool)
    keep = ~rigid
    warnings = []
    wanted = parse_modes(modes)
    if wanted is not None:
        unknown = sorted(set(wanted) - set(numbers.tolist()))
        if unknown:
            raise ParameterError("modes", f"mode {unknown[0]} is not in {source or 'the input'} "
                                          f"(it has {ranges(numbers)})")
        for n in sorted(set(wanted) & set(numbers[rigid].tolist())):
            warnings.append(f"mode {n} was asked for but is a rigid-body mode: removed")
        keep &= np.isin(numbers, wanted)
    by_modes = keep.copy()
    if max_frequency is not None:
        try:
            fmax = float(max_frequency)
        except (TypeError, ValueError):
            raise ParameterError("max_frequency", f"{max_frequency!r}: expected a number of Hz") from None
        if not fmax > 0:
            raise ParameterError("max_frequency", f"{max_frequency} Hz, expected > 0")
        keep &= frequency <= fmax
    flexible = ~rigid
    if flexible.any() and not keep.any():
        if not allow_rigid:
            if by_modes.any():      # max_frequency removed what modes left
                first = int(np.flatnonzero(by_modes)[np.argmin(frequency[by_modes])])
                raise ParameterError(
                    "max_frequency", f"{max_frequency} Hz is below the first flexible mode selected "
                    f"(mode {int(numbers[first])} at {frequency[first]:.6g} Hz): the model would have no "
                    "modes; raise it, or ask for a rigid model explicitly (allow_rigid)")
            raise ParameterError("modes", f"{modes!r} selects only rigid-body modes: the model would have "
                                          "no modes; ask for a rigid model explicitly (allow_rigid)")
        warnings.append("no flexible mode is left after the mode selection: the model is rigid (as asked)")
    elif rigid.any() and not flexible.any():
        # the input itself has no flexible mode (a run asked for too few modes, or a
        # results file cut short after its rigid-body ones): a rigid model nobody asked for
        if not allow_rigid:
            raise ParameterError("allow_rigid", f"every mode of {source or 'the input'} ({ranges(numbers)}) is a "
                                                "rigid-body mode: the model would have no modes; ask for a rigid "
                                                "model explicitly")
        warnings.append("the input has no flexible mode: the model is rigid (as asked)")
    index = np.flatnonzero(keep)
    dropped = [int(n) for n, k, r in zip(numbers, keep, rigid) if not k and not r]
    return Selection(index=index, kept=[int(n) for n in numbers[index]], dropped=dropped, warnings=warnings)


def damping_ratios(damping_ratio, n_kept: int) -> np.ndarray:
    """zeta (n_kept,) from one value for all kept modes or one per kept mode;
    ParameterError "damping_ratio" unless every value is finite and >= 0."""
    try:
        zeta = np.asarray(damping_ratio, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError("damping_ratio", f"{damping_ratio!r}: expected a number or one per kept mode") from None
    if not np.all(np.isfinite(zeta)) or np.any(zeta < 0):
        raise ParameterError("damping_ratio", f"{zeta.tolist()}: expected finite values >= 0")
    if zeta.size == 1:
        return np.full(n_kept, zeta[0])
    if zeta.size != n_kept:
        raise ParameterError("damping_ratio", f"{zeta.size} values for {n_kept} kept modes")
    return zeta
