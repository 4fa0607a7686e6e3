"""Options and helpers shared by the commands (STYLE.md section 12)."""
from __future__ import annotations

from pathlib import Path

import click

from ..errors import Fe2flexError


def output_option(default=None, help="output model file (HDF5)"):
    return click.option("-o", "--output", "output", type=click.Path(dir_okay=False, path_type=Path),
                        default=default, required=default is None, help=help)


def json_option():
    return click.option("--json", "as_json", is_flag=True, help="machine-readable output on stdout")


def read_text(path: Path, what: str) -> str:
    """The text of ``path``; a missing or unreadable file is a one-line error."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise Fe2flexError(f"{path}: no such {what}") from None
    except IsADirectoryError:
        raise Fe2flexError(f"{path}: is a directory, expected a {what}") from None
    except UnicodeDecodeError:
        raise Fe2flexError(f"{path}: not a text file (expected a {what})") from None
