"""Every document a command's --help (or the README) points to exists, and each
one generated from its JSON is the text the generator writes today."""
import re
from pathlib import Path

import click
import pytest

from fe2flex.cli.main import COMMANDS, cli
from fe2flex.formats.schema_doc import render

ROOT = Path(__file__).resolve().parents[1]
DOC = re.compile(r"\b((?:schemas|docs)/[\w.-]+\.md)\b")


def _help(command: str) -> str:
    cmd = cli.get_command(None, command)
    with click.Context(cmd, info_name=command, parent=click.Context(cli, info_name="fe2flex")) as ctx:
        return cmd.get_help(ctx) + "\n" + (cmd.__doc__ or "") + "\n" + (cmd.help or "")


def _documents() -> dict:
    """document path -> where it is pointed to from."""
    found = {}
    for command in sorted(COMMANDS):
        for d in DOC.findall(" ".join(_help(command).split())):
            found.setdefault(d, f"fe2flex {command} --help")
    for d in DOC.findall((ROOT / "README.md").read_text()):
        found.setdefault(d, "README.md")
    return found


def test_build_help_points_to_the_build_spec_document():
    assert "schemas/build-spec.md" in " ".join(_help("build").split())


@pytest.mark.parametrize("doc", sorted(_documents()))
def test_every_document_pointed_to_exists_and_the_generated_ones_are_current(doc):
    path = ROOT / doc
    assert path.is_file(), f"{_documents()[doc]} points to {doc}, which does not exist"
    text = path.read_text()
    m = re.search(r"<!-- generated from schemas/([\w.-]+\.json) by", text)
    if m:
        assert text == render(m.group(1)), f"{doc} is stale: python -m fe2flex.formats.schema_doc {m.group(1)} > {doc}"


def test_the_build_spec_document_lists_every_key_the_parser_reads():
    import json
    spec = json.loads((ROOT / "schemas" / "build-spec-v1.json").read_text())["sections"]
    text = (ROOT / "schemas" / "build-spec.md").read_text()
    for section, s in spec.items():
        for key in s["keys"]:
            assert f"| `{key}` |" in text, (section, key)


def _table_rows() -> dict:
    """command -> its row of the README's command table."""
    rows = [line for line in (ROOT / "README.md").read_text().splitlines() if line.startswith("| `fe2flex ")]
    return {row.split("`")[1].split()[1]: row for row in rows}


def test_the_readme_command_table_has_a_row_per_command():
    assert set(_table_rows()) == set(COMMANDS)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_the_readme_command_row_names_every_option_and_no_other(command):
    # the options as the command declares them against the README's row: an option
    # renamed, added or dropped without the table (linearize's --hypotheses was missing)
    row = _table_rows()[command]
    cmd = cli.get_command(None, command)
    opts = {o for p in cmd.params for o in [*getattr(p, "opts", []), *getattr(p, "secondary_opts", [])]}
    named = set(re.findall(r"(?<![\w\-\[])(--?[a-z][\w-]*)", row))
    assert named <= opts, f"the README names {sorted(named - opts)} for `fe2flex {command}`, which has no such option"
    # -o/--output, -q/--quiet, --out-dir, --help: by their short form or the table's common text
    missing = [o for o in opts if o.startswith("--") and o not in row
               and o not in ("--output", "--quiet", "--out-dir", "--help")]
    assert not missing, f"the README's row for `fe2flex {command}` omits {missing}"
