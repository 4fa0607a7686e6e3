"""`fe2flex mount-wheels MODEL.h5 WHEELS.toml -o OUT.h5`: put a wheel cluster on
a model (typically one from `extract`, whose FE model has no actuators)."""
from __future__ import annotations

from pathlib import Path

import click

from .options import (FILE, checked_model, emit_json, force_option, output_option, read_text, refuse_overwrite,
                      same_file, say, summary_options)


@click.command("mount-wheels")
@click.argument("model_file", type=FILE)
@click.argument("wheels_file", type=FILE)
@output_option(help="output model file (HDF5); MODEL_FILE itself only with --replace")
@click.option("--masses-included", is_flag=True,
              help="the model's mass properties already hold the wheels (as FE point masses); "
                   "by default their masses are added as points at their positions")
@click.option("--replace", "replace_wheels", is_flag=True,
              help="replace wheels the model already has (and allow -o MODEL_FILE: rewrite it in place)")
@force_option("mount wheels on")
@summary_options
def command(model_file: Path, wheels_file: Path, output: Path, masses_included: bool,
            replace_wheels: bool, force: bool, quiet: bool, as_json: bool):
    """Mount the [[wheel]] tables of WHEELS_FILE (keys as in a build spec) on MODEL_FILE.

    Positions and axes are in the model's body frame (about its O: see `inspect`)."""
    from ..errors import Fe2flexError, SpecError
    from ..formats.build_spec import wheels_from_spec
    from ..summary import format_summary, model_summary
    if not replace_wheels and same_file(output, model_file):
        raise Fe2flexError(f"-o {output}: is MODEL_FILE; give --replace to rewrite it in place")
    refuse_overwrite({"MODEL_FILE": model_file, "WHEELS_FILE": wheels_file}, {"-o": output},
                     in_place={"-o": "MODEL_FILE"})
    # a model `validate` rejects gives a model with wheels that it rejects too
    model = checked_model(model_file, force, "mount wheels on")
    wheels = wheels_from_spec(read_text(wheels_file, "wheel file (TOML)"), name=str(wheels_file))
    if model.n_wheels and not replace_wheels:
        raise SpecError(f"{model_file}: already has {model.n_wheels} wheels; give --replace to replace them")
    model = model.without_wheels()
    model = model.with_wheels(wheels, add_point_masses=not masses_included)
    model.save(output)
    if as_json:
        emit_json(dict(model_summary(model), output=str(output)))
        return
    say(format_summary(model), quiet)
    say(f"wrote {output}", quiet)
