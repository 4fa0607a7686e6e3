"""`fe2flex demo [--out-dir DIR]`: the whole chain on the bundled spacecraft.

Extracts the CalculiX spacecraft (sample_meshes/calculix/spacecraft_hub_clamped.*:
a bus with two 8 m solar array wings, first bending 0.15 Hz, and a 4 m boom; the
appendages' modes relative to the rigid bus, the rigid platform + flexible
appendages of docs/theory.md §2.8), mounts a four-VSCMG pyramid on it and slews it
30 deg in about a minute in closed loop (fe2flex/data/demo/closed_loop_slew.toml:
quaternion feedback at 10 Hz along an eigenaxis slew, VSCMG steering). Writes
demo.h5 (the model), demo-states.h5 (the time histories with the controller's
record) and demo.rrd (open with `rerun demo.rrd`), and prints the model, what the
slew achieved (pointing error, settling, the arrays' tip deflection), the
truncation table and the same closed loop on the rigid model.

The sample is taken from the source tree's sample_meshes/calculix/ when fe2flex
runs from a checkout, else from the installed package data (fe2flex.samples, which
pyproject.toml maps to sample_meshes/calculix).
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import math

import click

from ..errors import Fe2flexError
from .options import emit_json, note, refuse_overwrite, say, summary_options, warn
from .progress import RunProgress

#: the pyramid of sample_meshes/vscmg_pyramid.toml (Schaub & Junkins' VSCMG
#: example inertias): skew angle beta = 54.74 deg, wheels 0.3 m from O
BETA = math.radians(54.74)
ARM = 0.3


def pyramid_wheels():
    """Four VSCMGs in the classic pyramid: gimbal axis j (theta = 0, 90, 180, 270
    deg) (cos th sin b, sin th sin b, cos b), spin axis at gimbal angle 0
    (-sin th, cos th, 0); 5 kg, Iws 0.1, Ys 0.13, Yt 0.04, Yg 0.03 kg m^2."""
    import numpy as np

    from ..model import WheelCluster
    th = np.radians([0.0, 90.0, 180.0, 270.0])
    g = np.stack([np.cos(th) * np.sin(BETA), np.sin(th) * np.sin(BETA), np.full(4, np.cos(BETA))], 1)
    s = np.stack([-np.sin(th), np.cos(th), np.zeros(4)], 1)
    pos = ARM * np.stack([np.cos(th), np.sin(th), np.zeros(4)], 1)
    return WheelCluster(pos, g, s, np.full(4, 5.0), np.full(4, 0.03), np.full(4, 0.13), np.full(4, 0.04),
                        np.full(4, 0.1), ("vscmg",) * 4)


def sample(frd_name: str, scenario_name: str) -> tuple[Path, Path]:
    """(.frd, scenario) of a bundled CalculiX sample: the checkout's if present,
    else the package data."""
    source_tree = Path(__file__).resolve().parents[2] / "sample_meshes" / "calculix" / frd_name
    if source_tree.exists():
        frd = source_tree
    else:  # installed: sample_meshes/calculix is the package fe2flex.samples (pyproject.toml)
        frd = Path(str(resources.files("fe2flex.samples").joinpath(frd_name)))
    scenario = Path(str(resources.files("fe2flex.data").joinpath("demo", scenario_name)))
    for p in (frd, frd.with_suffix(".inp"), scenario):
        if not p.exists():
            raise Fe2flexError(f"demo input {p} is missing from the installation")
    return frd, scenario


def demo_inputs() -> tuple[Path, Path]:
    """(spacecraft_hub_clamped.frd, closed_loop_slew.toml): the demo's spacecraft
    and slew. (A free-free run would do for extraction, but its modes about the
    centre of mass have L = S = 0: they carry no linear coupling, and the slew
    would show no flexibility.)"""
    return sample("spacecraft_hub_clamped.frd", "closed_loop_slew.toml")


def bus_sample() -> tuple[Path, Path]:
    """(bus_hub_clamped.frd, slew.toml): the smaller bus with an open-loop gimbal
    slew (the demo before the spacecraft; benchmarks/bench_simulate.py runs it)."""
    return sample("bus_hub_clamped.frd", "slew.toml")


def demo_model(frd: Path, damping_ratio: float = 0.005):
    """The sample extracted about its centre of mass, with the VSCMG pyramid mounted."""
    from ..extraction import extract
    model, _ = extract(frd, damping_ratio=damping_ratio)
    return model.with_wheels(pyramid_wheels())


#: the truncation table's mode counts ("all" is the run itself)
TRUNCATION = "1,2,4,8,all"


@click.command("demo")
@click.option("--out-dir", type=click.Path(file_okay=False, path_type=Path), default=Path("."),
              show_default=True, help="where demo.h5, demo-states.h5 and demo.rrd go")
@summary_options
def command(out_dir: Path, quiet: bool, as_json: bool):
    """Extract the bundled CalculiX spacecraft, slew it in closed loop with four VSCMGs, write the files."""
    from ..h5.states import write_states
    from ..simulation.flexibility import appendage_tips, format_flexibility, rigid_comparison, tip_deflection
    from ..simulation.report import format_report, jsonable, run_report
    from ..simulation.run import simulate
    from ..simulation.scenario import load_scenario
    from ..simulation.studies import mode_counts, truncation_study
    from ..summary import format_summary, model_summary
    from ..viz.rerun_log import write_rrd
    from ..viz.series import recording_name
    text = not (quiet or as_json)
    frd, scenario_file = demo_inputs()
    paths = out_dir / "demo.h5", out_dir / "demo-states.h5", out_dir / "demo.rrd"
    refuse_overwrite({"the sample": frd, "its deck": frd.with_suffix(".inp"), "its .dat": frd.with_suffix(".dat"),
                      "the scenario": scenario_file}, dict(zip(("demo.h5", "demo-states.h5", "demo.rrd"), paths)))
    out_dir.mkdir(parents=True, exist_ok=True)
    if not quiet:
        note(f"extracting {frd} ...")
    model = demo_model(frd)
    model.save(paths[0])
    if text:
        say(format_summary(model))
    sc = load_scenario(scenario_file)
    if not quiet:
        note(f"simulating {scenario_file.name} ({sc.duration:g} s, closed loop) ...")
    traj = simulate(model, sc, progress=RunProgress(quiet))
    write_states(traj, paths[1], model_source=model.source, scenario=str(scenario_file))
    report = run_report(model, sc, traj)
    if not quiet:
        note(f"truncation study ({TRUNCATION} modes) and the rigid model, in closed loop ...")
    counts, _ = mode_counts(TRUNCATION, model.n_modes)
    report["truncation"] = truncation_study(model, sc, counts, reference=traj)
    # the recording after the study: its summary and bar charts show the truncation too
    write_rrd(traj, model, paths[2], report=report,
              name=recording_name(paths[0], f"demo {scenario_file.name}", traj))
    rigid = simulate(model, sc, hypotheses="rigid")
    tips = appendage_tips(model)
    deflection = tip_deflection(traj, model, tips)
    if as_json:
        flex = {"tips": tips.tolist(), "peak_tip_deflection": deflection.max(axis=0).tolist(),
                "flexible": traj.info["control"], "rigid": rigid.info["control"]}
        emit_json({"model": model_summary(model), "run": jsonable(report), "flexibility": jsonable(flex),
                   "outputs": [str(p) for p in paths]})
    elif text:
        say(format_report(report))
        rows = rigid_comparison(traj.info["control"], rigid.info["control"])
        say(format_flexibility(tips, deflection, traj, rows))
        for p in paths:
            say(f"wrote {p}")
        say(f"open the recording with:  rerun {paths[2]}")
    for w in report["warnings"]:   # on stderr, after the report they qualify
        warn(w)
