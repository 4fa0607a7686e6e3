"""`fe2flex extract INPUT [-o MODEL.h5]`: FE modal output -> model file, the
summary on stdout, warnings and the progress bar on stderr."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import click

from .options import (FILE, emit_json, output_option, progress_bar, refuse_overwrite, say, summary_options,
                      warn)

#: inputs larger than this (bytes) get a progress bar on stderr
PROGRESS_ABOVE = 20_000_000


def _floats(text: str, n: int | None = None) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise click.BadParameter(f"{text!r}: expected comma-separated numbers") from None
    if n is not None and len(vals) != n:
        raise click.BadParameter(f"{text!r}: expected {n} numbers, got {len(vals)}")
    return vals


def _number_or_sets(ctx, param, values):
    """('2700',) -> 2700.0; ('panel=1500', 'boom=2700') -> {'panel': 1500, 'boom': 2700}: set
    names as typed (a reader matches them by its format's rule: ccx's ignore case, Gmsh's
    and meshio's do not), so its errors name what the user typed."""
    if not values:
        return None
    out = {}
    for v in values:
        name, eq, num = v.rpartition("=")
        try:
            x = float(num)
        except ValueError:
            raise click.BadParameter(f"{v!r}: expected NUMBER or SET=NUMBER") from None
        out[name if eq else None] = x
    return out[None] if list(out) == [None] else out


def _origin(ctx, param, text):
    return text.lower() if text.lower() in ("com", "fe") else _floats(text, 3)


def _axes(ctx, param, text):
    return None if text is None else [_floats(text, 9)[i:i + 3] for i in (0, 3, 6)]


def _damping(ctx, param, text):
    zeta = _floats(text)
    return zeta if len(zeta) > 1 else zeta[0]


def _frequencies(ctx, param, text):
    return None if text is None else _floats(text)


def _mode_fields(ctx, param, values):
    """('mode_*',) -> 'mode_*' (one glob); ('a', 'b') -> ['a', 'b']; () -> None."""
    if not values:
        return None
    if len(values) == 1 and any(c in values[0] for c in "*?["):
        return values[0]
    return list(values)


def report_dict(report, output: Path) -> dict:
    """The ExtractReport as JSON-ready data (the model as `inspect --json` shows it)."""
    from ..simulation.report import jsonable
    from ..summary import model_summary
    d = {f.name: getattr(report, f.name) for f in dataclasses.fields(report) if f.name != "model"}
    d = {k: dataclasses.asdict(v) if dataclasses.is_dataclass(v) else v for k, v in d.items()}  # quadrature
    d["crosscheck"] = {k: row.as_dict() for k, row in report.crosscheck.items()}
    d["model"] = model_summary(report.model)
    d["output"] = str(output)
    return jsonable(d)


@click.command("extract")
@click.argument("input", type=FILE)
@click.option("--deck", type=FILE, help="the deck: CalculiX .inp, Nastran .bdf/.dat/.nas (default: beside INPUT)")
@output_option(required=False, help="model file (default INPUT with the suffix .h5)")
@click.option("--density", multiple=True, callback=_number_or_sets,
              help="NUMBER for all, or SET=NUMBER (repeatable), input units")
@click.option("--thickness", multiple=True, callback=_number_or_sets, help="shell thickness: NUMBER or SET=NUMBER")
@click.option("--area", multiple=True, callback=_number_or_sets, help="beam cross-section area: NUMBER or SET=NUMBER")
@click.option("--origin", default="com", show_default=True, callback=_origin, help="com | fe | X,Y,Z (input units)")
@click.option("--axes", default=None, callback=_axes, help="9 numbers, rows = body axes in FE coordinates")
@click.option("--modes", default=None, help="solver mode numbers, e.g. 1-12,15")
@click.option("--max-frequency", type=float, default=None, help="keep modes up to HZ")
@click.option("--allow-rigid", is_flag=True, help="accept a selection that leaves no flexible mode (a rigid model)")
@click.option("--damping-ratio", default="0", show_default=True, callback=_damping,
              help="one value or one per kept mode")
# the rows of fe2flex.extraction.units.UNIT_SYSTEMS (not imported here: start-up stays light)
@click.option("--units", type=click.Choice(["SI", "mm-t-s", "mm-kg-s", "in-lbf-s", "ft-lbf-s"]), default="SI",
              show_default=True)
@click.option("--no-surface", is_flag=True, help="leave the surface mesh out")
@click.option("--mode-field", multiple=True, callback=_mode_fields,
              help="meshio inputs: point-data array of a mode (repeatable, in mode order) or one glob")
@click.option("--frequencies", default=None, callback=_frequencies,
              help="meshio inputs: the modes' frequencies, Hz, comma-separated")
@summary_options
def command(input: Path, output: Path | None, deck, no_surface: bool, mode_field, quiet: bool, as_json: bool,
            **options):
    """Integrate FE modal output (CalculiX .frd + deck, or any registered reader) into a model file."""
    from ..extraction import extract
    from ..readers import input_files
    label = "-o" if output is not None else "the default -o (INPUT with the suffix .h5)"
    output = output if output is not None else input.with_suffix(".h5")
    read = [(f"read with INPUT {input}", p) for p in input_files(input, deck=deck)[1:]]
    refuse_overwrite([("INPUT", input), ("--deck", deck), *read], {label: output})
    big = input.is_file() and input.stat().st_size > PROGRESS_ABOVE
    with progress_bar(big and not quiet, "reading") as progress:
        model, report = extract(input, deck=deck, surface=not no_surface, mode_fields=mode_field,
                                progress=progress, **options)
    model.save(output)
    for w in report.warnings:
        warn(w)
    if as_json:
        emit_json(report_dict(report, output))
        return
    say(dataclasses.replace(report, warnings=[]).summary(), quiet)
    say(f"wrote {output}", quiet)


#: library keywords whose flag is not their own name (see main._flag)
command.api_flags = {"path": "INPUT", "surface": "--no-surface", "mode_fields": "--mode-field"}
