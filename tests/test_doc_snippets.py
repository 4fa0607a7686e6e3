"""The h5py snippets the format documents show run as written on a file fe2flex
wrote, and give finite figures: a new user copies them first."""
from __future__ import annotations

import re
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from fe2flex.h5.states import write_states

from synthetic_run import make_trajectory

ROOT = Path(__file__).resolve().parents[1]


def _python_blocks(doc: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", doc.read_text(), re.S)


def test_the_states_snippet_gives_a_finite_drift_on_a_run_from_rest(tmp_path):
    # a run from rest (the demo's slew) has H = 0 throughout: the snippet divided by |H(0)|
    traj = make_trajectory(nt=11)
    traj = replace(traj, angular_momentum=np.zeros_like(traj.angular_momentum))
    write_states(traj, tmp_path / "OUT.h5", model_source="m.h5", scenario="from rest")
    (block,) = _python_blocks(ROOT / "schemas" / "states.md")
    scope: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # numpy's divide-by-zero warning fails the test
        exec(compile(block.replace('"OUT.h5"', repr(str(tmp_path / "OUT.h5"))), "states.md", "exec"), scope)
    assert scope["drift_H"] == 0.0 and np.isfinite(scope["drift_H"])
