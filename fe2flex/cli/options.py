"""Options and helpers every command shares (STYLE.md section 12): the common
options (-o, -q/--quiet, --json), the guard that no output lands on an input,
messages on stderr, the progress bar, and reading a text input."""
from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

import click

from ..errors import Fe2flexError

#: a file argument or option (existence is checked by the library, which names
#: what it expected: "no such scenario file", "not an HDF5 file", ...)
FILE = click.Path(dir_okay=False, path_type=Path)


def output_option(required: bool = True, help: str = "output model file (HDF5)"):
    """``-o/--output PATH``. Required unless the command derives a default (then
    it passes required=False and fills the default itself). No ``default=`` is
    given to click: click >= 8.2 does not enforce ``required`` when one is."""
    return click.option("-o", "--output", "output", type=FILE, required=required, help=help)


def quiet_option(help: str = "print nothing but warnings and errors (on stderr)"):
    return click.option("-q", "--quiet", "quiet", is_flag=True, help=help)


def json_option(help: str = "print the summary as JSON on stdout instead of text"):
    return click.option("--json", "as_json", is_flag=True, help=help)


def summary_options(f):
    """``-q/--quiet`` and ``--json``, for a command that prints a summary."""
    return quiet_option()(json_option()(f))


def force_option(verb: str):
    """``--force``: ``verb`` (simulate, linearise, export) a model `validate` rejects."""
    return click.option("--force", is_flag=True,
                        help=f"{verb} a model that `fe2flex validate` rejects (its problems are warned about)")


def checked_model(model_file: Path, force: bool, verb: str):
    """The model of ``model_file``; one that `validate` rejects is refused
    (Fe2flexError naming its first problem) unless ``force``, then warned about:
    what a command makes of it (a run, a linear model, a 42 flex file) would not
    mean anything."""
    from .. import load
    from ..h5.validate import validate_file
    problems = validate_file(model_file)
    if problems and not force:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise Fe2flexError(f"{model_file}: fails `fe2flex validate`: {problems[0]}{more}; "
                           f"give --force to {verb} it anyway")
    for p in problems:
        warn(f"{model_file}: {p} (going on: --force)")
    return load(model_file)


def say(text: str, quiet: bool = False) -> None:
    """Data on stdout (the summary, "wrote ..."), unless ``quiet``."""
    if not quiet:
        click.echo(text)


def note(text: str) -> None:
    """A message for the person at the terminal, on stderr: never mixed with data."""
    click.echo(text, err=True)


def warn(text: str) -> None:
    note(f"warning: {text}")


def emit_json(data) -> None:
    click.echo(json.dumps(data, indent=2))


@contextlib.contextmanager
def progress_bar(show: bool, label: str = ""):
    """A progress callback ``progress(stage, fraction)`` drawing a bar on stderr
    while the block runs (nothing when ``show`` is false)."""
    if not show:
        yield lambda stage, frac: None
        return
    with click.progressbar(length=100, label=label, file=click.get_text_stream("stderr")) as bar:
        def progress(stage: str, frac: float) -> None:
            bar.label = stage
            bar.update(max(0, int(100 * frac) - bar.pos))
        yield progress


# -- outputs never overwrite inputs (README, "No command writes over its input")

def same_file(a, b) -> bool:
    """Do ``a`` and ``b`` name one file? Existing files by device and inode
    (hard and symbolic links included), otherwise by their resolved paths."""
    a, b = Path(a), Path(b)
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.normcase(a.resolve()) == os.path.normcase(b.resolve())


def refuse_overwrite(inputs: dict, outputs: dict, in_place: dict | None = None) -> None:
    """Refuse (one-line error) an output that is one of the inputs, two outputs
    on one file, or an output its directory will not take (before any work). ``inputs`` and ``outputs`` map what the user calls each
    file (an argument's name, an option's flag) to its path (None: not given),
    as a dict or as (name, path) pairs.
    ``in_place`` maps an output's name to the one input it may replace, for the
    command that says so explicitly (``mount-wheels --replace``)."""
    def pairs(d):
        return [(k, Path(p)) for k, p in (d.items() if isinstance(d, dict) else d) if p is not None]
    ins, outs = pairs(inputs), pairs(outputs)
    allowed = in_place or {}
    for o_name, o in outs:
        for i_name, i in ins:
            if allowed.get(o_name) == i_name:
                continue
            if same_file(o, i):
                raise Fe2flexError(f"{o_name} {o}: is an input ({i_name}{'' if o == i else f' {i}'}); "
                                   "fe2flex never writes over its inputs: choose another output path")
    for n, (a_name, a) in enumerate(outs):
        for b_name, b in outs[n + 1:]:
            if same_file(a, b):
                raise Fe2flexError(f"{a_name} and {b_name} are the same file ({a}): give each output its own path")
    from ..atomic import check_writable
    for _, o in outs:
        if o.parent.is_dir():   # a directory the command makes itself (demo --out-dir) is checked when made
            check_writable(o)   # before the work: a long run must not end in "cannot write"


def read_text(path: Path, what: str) -> str:
    """The text of ``path``; a missing or unreadable file is a one-line error."""
    from ..formats.key_table import read_text as read
    return read(path, what, Fe2flexError)
