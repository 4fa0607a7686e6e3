"""`fe2flex export MODEL.h5 --to 42 -o DIR`: the model as another tool's files
(docs/42.md for NASA 42's flex, node and spacecraft files)."""
from __future__ import annotations

from pathlib import Path

import click

from ..errors import ParameterError
from .options import FILE, checked_model, force_option, quiet_option, refuse_overwrite, say


def _point(text: str) -> tuple[float, float, float]:
    try:
        x = tuple(float(v) for v in text.split(","))
    except ValueError:
        x = ()
    if len(x) != 3:
        raise ParameterError("--node-at", f"{text!r} is not X,Y,Z in metres")
    return x


@click.command("export")
@click.argument("model_file", type=FILE)
@click.option("--to", "target", type=click.Choice(["42"]), required=True, help="the tool: 42 (NASA GSFC's 42)")
@click.option("-o", "--out-dir", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="directory to write into (it must exist)")
@click.option("--name", default=None, help="base of the file names (default: the model file's stem)")
@click.option("--node", "nodes", type=int, multiple=True,
              help="an analysis node at surface point N (0-based index into /mesh/surface/points); repeatable")
@click.option("--node-at", "nodes_at", multiple=True,
              help="an analysis node at the surface point nearest X,Y,Z (m, body axes about O); repeatable")
@click.option("--second-order", is_flag=True,
              help="set 42's '2nd Order Flex' flag in the SC block (docs/42.md: what it adds)")
@force_option("export")
@quiet_option()
def command(model_file: Path, target: str, out_dir: Path, name: str | None, nodes: tuple, nodes_at: tuple,
            second_order: bool, force: bool, quiet: bool):
    """Write MODEL_FILE as body 0 of a 42 spacecraft: its flex file, node file
    and the body block to paste into the SC file (docs/42.md)."""
    from ..export import body0, write_42
    from ..export.nasa42_files import file_names
    base = name or model_file.stem
    refuse_overwrite({"MODEL_FILE": model_file},
                     {f"--out-dir's {kind} file": out_dir / f for kind, f in file_names(base).items()})
    model = checked_model(model_file, force, "export")
    b = body0(model, points=nodes, near=[_point(t) for t in nodes_at])   # nodes -> --node (cli/main.py)
    paths = write_42(b, out_dir, base, second_order=second_order, source=model_file.name)
    for kind in ("flex", "nodes", "sc"):
        if kind in paths:
            say(f"wrote {paths[kind]}", quiet)
    if b.n_modes and not quiet:
        click.echo(f"42 needs DTSIM <= {b.max_step:.6g} s for these {b.n_modes} modes "
                   f"(42 suggests < {b.suggested_step:.6g} s)")


command.api_flags = {"near": "--node-at"}
