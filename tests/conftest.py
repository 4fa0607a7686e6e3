"""Fixtures shared by several test files."""
import signal

import pytest

from cli_helpers import run

# A shell without job control starts a background command (`.ci/run &`, nohup) with
# SIGINT ignored, Python then installs no handler, and the children inherit the
# ignoring: the interrupt tests would send SIGINT into nothing and fail (seen in a
# fresh-clone run). Ctrl-C is what they test, so the suite starts from Python's own
# handler, which its subprocesses see as the default (an exec resets a handled signal).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory):
    """`fe2flex demo --out-dir DIR --json` run once (15-20 s under load: the closed-loop slew,
    four truncated runs and the rigid one): (click Result, DIR)."""
    out = tmp_path_factory.mktemp("demo")
    return run("demo", "--out-dir", out, "--json"), out
