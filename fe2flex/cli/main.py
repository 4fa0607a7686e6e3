"""The `fe2flex` command group and its one entry point: every error a command
raises becomes one line on stderr and an exit code of fe2flex/cli/exit_codes.py
here, at the edge (STYLE.md section 7: the library raises, the CLI decides).

Command modules import only click and light parts of fe2flex at module level,
so `fe2flex --help`, `inspect` and `validate` start without rerun, scipy's
integrators or numba (a test checks sys.modules)."""
from __future__ import annotations

import importlib
import os
import re
import sys

import click

from .. import __version__
from ..errors import ChecksFailed, Fe2flexError, Interrupted, ParameterError
from .exit_codes import EXIT_ERROR, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_INVALID, EXIT_OK

#: command name -> module of fe2flex.cli defining ``command``
COMMANDS = {"build": "build", "demo": "demo", "export": "export", "extract": "extract", "inspect": "inspect_cmd",
            "linearize": "linearize", "mount-wheels": "mount_wheels", "simulate": "simulate",
            "sweep": "sweep", "sweep-report": "sweep_report", "validate": "validate"}


def _flag(command: click.Command | None, parameter: str) -> str:
    """The command-line name of the library keyword ``parameter`` in ``command``:
    the option whose parameter name it is (max_frequency -> --max-frequency), or
    one the command declares in ``api_flags`` (mode_fields -> --mode-field)."""
    if command is not None:
        declared = getattr(command, "api_flags", {})
        if parameter in declared:
            return declared[parameter]
        for p in command.params:
            if p.name == parameter and isinstance(p, click.Option):
                return max(p.opts, key=len)
            if p.name == parameter and isinstance(p, click.Argument):
                return p.human_readable_name
    return parameter


def _flags_in(command: click.Command | None, text: str) -> str:
    """``text`` with each library keyword of ``command`` that has an underscore
    (allow_rigid: unambiguous, unlike "modes") written as its flag (--allow-rigid)."""
    if command is None:
        return text
    names = {p.name for p in command.params if p.name and "_" in p.name} | set(getattr(command, "api_flags", {}))
    for name in sorted(names, key=len, reverse=True):
        if "_" in name:
            text = re.sub(rf"(?<![\w-]){name}(?!\w)", _flag(command, name), text)
    return text


def _usage_line(e: click.UsageError) -> str:
    msg = " ".join(e.format_message().split()).replace(". (", " (")
    msg = msg[:1].lower() + msg[1:] if msg[:2] != msg[:2].upper() else msg
    where = f" (see '{e.ctx.command_path} --help')" if e.ctx is not None else ""
    return f"fe2flex: error: {msg.rstrip('.')}{where}"


def _os_reason(e: OSError) -> str:
    reason = e.strerror or str(e)
    return f"{e.filename}: {reason}" if getattr(e, "filename", None) else reason


class _CtrlC(Exception):
    """Ctrl-C carried past click's own handler (which prints an empty line on
    stderr before its Abort) to ``main``'s one line."""


class Fe2flexGroup(click.Group):
    """The fe2flex group: commands registered from COMMANDS, errors mapped to
    exit codes in ``main`` (the console script and click's test runner both
    call it)."""

    def list_commands(self, ctx):
        return sorted(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        return importlib.import_module(f"{__package__}.{COMMANDS[name]}").command

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt:
            raise _CtrlC() from None
        except ParameterError as e:  # the library names its keyword; the user typed a flag
            sub = ctx.invoked_subcommand and self.get_command(ctx, ctx.invoked_subcommand)
            flag = _flag(sub, e.parameter)
            text = str(e)
            if text.startswith(f"{e.parameter}: "):
                text = text[len(e.parameter) + 2:]
            raise ParameterError(flag, _flags_in(sub, text)) from None

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        code = EXIT_OK
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
            code = rv if isinstance(rv, int) else EXIT_OK
        except getattr(click.exceptions, "NoArgsIsHelpError", ()) as e:  # bare `fe2flex`
            e.show()
            code = EXIT_ERROR
        except click.UsageError as e:
            click.echo(_usage_line(e), err=True)
            code = EXIT_ERROR
        except click.ClickException as e:
            click.echo(f"fe2flex: error: {e.format_message()}", err=True)
            code = EXIT_ERROR
        except (click.Abort, KeyboardInterrupt, _CtrlC):  # click turns Ctrl-C into Abort
            click.echo("fe2flex: interrupted", err=True)
            code = EXIT_INTERRUPTED
        except Interrupted as e:
            click.echo(f"fe2flex: {e}", err=True)
            code = EXIT_INTERRUPTED
        except ChecksFailed as e:  # the work ran, the verdict is no: details are above
            click.echo(f"fe2flex: {e}", err=True)
            code = EXIT_INVALID
        except Fe2flexError as e:
            click.echo(f"fe2flex: error: {e}", err=True)
            code = EXIT_ERROR
        except OSError as e:  # a file the OS refused (permissions, disk full, ...)
            click.echo(f"fe2flex: error: {_os_reason(e)}", err=True)
            code = EXIT_ERROR
        except MemoryError:
            click.echo("fe2flex: error: out of memory", err=True)
            code = EXIT_ERROR
        except Exception as e:  # a bug, not bad input: still one line, unless debugging
            if os.environ.get("FE2FLEX_DEBUG"):
                raise
            click.echo(f"fe2flex: internal error: {type(e).__name__}: {e} "
                       "(a defect in fe2flex; FE2FLEX_DEBUG=1 shows where)", err=True)
            code = EXIT_INTERNAL
        if not standalone_mode:
            return code
        sys.exit(code)


@click.group("fe2flex", cls=Fe2flexGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(version=__version__, prog_name="fe2flex")
def cli():
    """fe2flex: FE modal output to an explicit flexible-spacecraft model, and its checks."""


def _leave(code: int) -> None:
    """End the process with ``code`` without the interpreter's teardown.

    The teardown frees every module's objects one by one; with numba, llvmlite
    and scipy loaded (simulate, demo, sweep, linearize) it took 1-3 s on this
    machine after the last line was printed (2.2 s after Ctrl-C's one line,
    whose goal is an exit within 0.5 s). What a normal exit does that matters
    is done here first: other threads joined (as threading's own shutdown does),
    the atexit handlers run (loggers, temporary files, rerun's), stdout and
    stderr flushed. Every file a command writes is closed before the command
    returns (atomic.py renames only closed files), so none is cut short."""
    import atexit
    import threading

    for t in threading.enumerate():
        if t is not threading.main_thread() and not t.daemon:
            t.join()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):     # a closed pipe (`fe2flex ... | head`)
            pass
    os._exit(code)


def main():  # console entry point
    _leave(cli.main(prog_name="fe2flex", standalone_mode=False))


if __name__ == "__main__":
    main()
