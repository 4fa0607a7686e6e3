"""`fe2flex inspect MODEL.h5 [--json]`."""
from __future__ import annotations

from pathlib import Path

import click

from .options import FILE, emit_json, json_option, say, warn


@click.command("inspect")
@click.argument("model_file", type=FILE)
@json_option()
def command(model_file: Path, as_json: bool):
    """Show a model's mass properties, modes (effective masses) and wheels."""
    from .. import load
    from ..h5.validate import validate_file
    from ..summary import format_summary, model_summary
    model = load(model_file)
    for problem in validate_file(model_file):   # the figures below are of a model that is not sound
        warn(f"{model_file}: {problem} (fails `fe2flex validate`)")
    if as_json:
        emit_json(model_summary(model))
    else:
        say(format_summary(model))
