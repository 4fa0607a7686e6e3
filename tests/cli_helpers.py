"""Run the fe2flex command line in-process and check the one-line error contract."""
from click.testing import CliRunner

from fe2flex.cli.main import cli


def run(*args):
    """Invoke `fe2flex ARGS`; returns click's Result (stdout, stderr apart)."""
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def assert_one_line_error(result, *fragments, code=1):
    """Non-zero exit ``code``, exactly one line on stderr that starts with
    'fe2flex: error:' and contains each fragment, and no traceback."""
    assert result.exit_code == code, (result.exit_code, result.output, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("fe2flex: error:"), lines[0]
    assert "Traceback" not in result.output + result.stderr
    for frag in fragments:
        assert frag in lines[0], (frag, lines[0])


def read_only_dir(tmp_path):
    """A directory this user may not write in: a mode-555 one, or sysfs for root
    (whom file modes do not stop); skips the test when there is none."""
    import os
    from pathlib import Path

    import pytest
    if os.geteuid() != 0:
        d = tmp_path / "ro"
        d.mkdir()
        d.chmod(0o555)
        return d
    try:
        (Path("/sys") / ".fe2flex-probe").touch()
    except OSError:
        return Path("/sys")
    pytest.skip("no directory this user cannot write to")
