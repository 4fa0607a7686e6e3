"""`fe2flex linearize MODEL.h5 [--about SCENARIO.toml | --at STATE.toml] -o LIN.h5|LIN.mat`:
the linear state-space model about an operating point (schemas/linear.md).

The point is rest (neither option), a scenario's [initial] state with its drive
and inputs at t = 0 (--about; with a [controller] table, the axes the controller
commands driven as it commands them, e.g. the VSCMG law's gimbal and spin
accelerations: the plant the controller sees), or a state file (--at: the keys of a scenario's
[initial] table at the top level, e.g. ``omega = [0, 0, 0.1]`` and
``wheel_speed = [300, 300, 300, 300]``). The output's suffix picks the format:
.h5/.hdf5 (HDF5), .mat (MATLAB).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import click

from ..errors import Fe2flexError, ScenarioError
from .options import (FILE, checked_model, emit_json, force_option, note, output_option, read_text, refuse_overwrite,
                      say, summary_options, warn)

FORMATS = {".h5": "hdf5", ".hdf5": "hdf5", ".mat": "mat"}


def state_point(model, path: Path, hypotheses: str):
    """The OperatingPoint of a state file (--at)."""
    from ..control import OperatingPoint
    from ..simulation.scenario import parse_scenario
    text = read_text(path, "state file (TOML)")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: not valid TOML: {e}") from None
    try:
        sc = parse_scenario({"initial": data}).fitted(model)
    except ScenarioError as e:
        raise ScenarioError(f"{path}: {str(e).replace('[initial].', '')}") from None
    return OperatingPoint.at_state(model, hypotheses=hypotheses, **{k: v for k, v in sc.initial.items()})


def parse_points(model, items) -> tuple[dict, list[str]]:
    """{name: surface point index} from NAME=X,Y,Z items (m, body axes, about O),
    each the surface point nearest to the coordinates; and a note per point."""
    import numpy as np
    points, notes = {}, []
    for item in items:
        name, sep, xyz = item.partition("=")
        try:
            p = np.array([float(v) for v in xyz.split(",")])
        except ValueError:
            p = np.zeros(0)
        if not sep or not name or p.shape != (3,):
            raise Fe2flexError(f"--point: {item!r} is not NAME=X,Y,Z (metres, body axes)")
        if model.surface is None:
            raise Fe2flexError(f"--point {name}: the model has no surface mesh (extract without --no-surface)")
        i, d = model.surface.nearest(p, f"--point {name}")
        points[name] = i
        notes.append(f"point {name}: surface point {i} at {np.round(model.surface.points[i], 6).tolist()} m "
                     f"({d:.3g} m from the coordinates given)")
    return points, notes


def format_summary(sys) -> str:
    """Sizes, the equilibrium line and the oscillatory poles."""
    import numpy as np
    from ..control.statespace import pole_resolution
    lines = [f"linear model: {sys.nx} states, {sys.nu} inputs, {sys.ny} outputs ({sys.form} form, "
             f"{sys.point.get('hypotheses', 'full')} equations)", sys.equilibrium_message()]
    lam, tol = sys.poles(), pole_resolution(sys.A)
    osc = [z for z in lam if z.imag > tol]
    lines.append(f"poles: {len(lam)} ({sum(abs(z) <= tol for z in lam)} at the origin, "
                 f"{len(sys.unstable_poles())} in the right half-plane)")
    if osc:
        lines += ["  #   frequency Hz   damping", *(f"{k:3d}  {abs(z) / (2 * np.pi):13.6g}  {-z.real / abs(z):8.4g}"
                                                   for k, z in enumerate(osc[:20]))]
        if len(osc) > 20:
            lines.append(f"  ... {len(osc) - 20} more")
    return "\n".join(lines)


def summary_dict(sys, output) -> dict:
    """`format_summary` as JSON-ready data: sizes, the equilibrium line, every pole [re, im] (1/s)."""
    from ..simulation.report import jsonable
    return jsonable({"states": sys.nx, "inputs": sys.nu, "outputs": sys.ny, "form": sys.form,
                     "hypotheses": sys.point.get("hypotheses", "full"), "equilibrium": sys.equilibrium_message(),
                     "poles": [[z.real, z.imag] for z in sys.poles()],
                     "unstable_poles": len(sys.unstable_poles()), "output": str(output)})


@click.command("linearize")
@click.argument("model_file", type=FILE)
@output_option(help="LIN.h5 (HDF5) or LIN.mat (MATLAB)")
@click.option("--about", "about", type=FILE, default=None,
              help="scenario TOML: its [initial] state, drive and inputs at t = 0 are the point "
                   "(a [controller] table: the axes it commands, driven as it commands them)")
@click.option("--at", "at", type=FILE, default=None,
              help="state TOML ([initial] keys at the top level) as the point; default: rest")
@click.option("--hypotheses", type=click.Choice(["full", "rigid", "no-translation"]), default=None,
              help="equations to linearise (default full; --about takes the scenario's)")
@click.option("--translation", is_flag=True, help="include the position and velocity of O as states")
@click.option("--point", "points", multiple=True, metavar="NAME=X,Y,Z",
              help="output the elastic displacement of the surface point nearest X,Y,Z (m, body axes); repeatable")
@click.option("--modal", is_flag=True, help="modal (block-diagonal) form")
@click.option("--trim", is_flag=True,
              help="first move the point to the equilibrium of eps and the wheel motors (static deflection, holding torques)")
@force_option("linearise")
@summary_options
def command(model_file, output, about, at, hypotheses, translation, points, modal, trim, force, quiet, as_json):
    """Linearise MODEL_FILE about an operating point; write A, B, C, D with names and units."""
    from ..control import OperatingPoint, linearize
    fmt = FORMATS.get(output.suffix.lower())
    if fmt is None:
        raise Fe2flexError(f"{output}: unknown output suffix {output.suffix!r} (use .h5, .hdf5 or .mat)")
    if about is not None and at is not None:
        raise Fe2flexError("--about and --at: give one operating point, not both")
    refuse_overwrite({"MODEL_FILE": model_file, "--about": about, "--at": at}, {"-o": output})
    if about is not None and hypotheses is not None:
        raise Fe2flexError("--hypotheses: --about takes the scenario's [simulation].hypotheses")
    model = checked_model(model_file, force, "linearise")
    if about is not None:
        from ..simulation.scenario import load_scenario
        point = OperatingPoint.from_scenario(model, load_scenario(about))
    elif at is not None:
        point = state_point(model, at, hypotheses or "full")
    else:
        point = OperatingPoint.at_state(model, hypotheses=hypotheses or "full")
    named, notes = parse_points(model, points)
    sys = linearize(model, point, translation=translation, points=named, modal=modal, trim=trim)
    sys.source = str(model_file)
    if fmt == "hdf5":
        from ..h5.linear import write_linear
        write_linear(sys, output)
        for name in named:
            if not name.isascii():   # stored as UTF-8 (h5/strings.py), which Octave 7's load() cannot convert
                warn(f"--point {name}: not ASCII, so {output}'s /outputs/name is UTF-8 text: h5py, h5dump and "
                     f"MATLAB's h5read read it, GNU Octave's load() stops at that group; an ASCII name "
                     f"loads everywhere")
    else:
        from ..control.matfile import write_mat
        write_mat(sys, output)
    if not quiet:
        for n in notes:
            note(n)
    if as_json:
        emit_json(summary_dict(sys, output))
    else:
        say(format_summary(sys), quiet)
        say(f"wrote {output}", quiet)
