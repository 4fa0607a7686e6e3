"""`fe2flex inspect MODEL.h5 [--json]`."""
from __future__ import annotations

import json
from pathlib import Path

import click

from .. import load
from ..summary import format_summary, model_summary
from .options import json_option


@click.command("inspect")
@click.argument("model_file", type=click.Path(path_type=Path))
@json_option()
def command(model_file: Path, as_json: bool):
    """Show a model's mass properties, modes (effective masses) and wheels."""
    model = load(model_file)
    if as_json:
        click.echo(json.dumps(model_summary(model), indent=2))
    else:
        click.echo(format_summary(model))
