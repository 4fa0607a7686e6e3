"""Each exit code of fe2flex/cli/exit_codes.py, for each command, through the one
entry point (cli/main.py): 0 ok, 1 bad input or usage, 2 checks failed, 3 a
defect inside fe2flex, 130 interrupted; and the README's tables say the same."""
import importlib
import re
from pathlib import Path

import click
import numpy as np
import pytest

from fe2flex.cli import exit_codes
from fe2flex.cli.main import COMMANDS, cli
from fe2flex.errors import Interrupted, ParameterError

from cli_helpers import assert_one_line_error, run
from model_factory import point_cloud_model

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "sample_meshes"
SHORT = "[simulation]\nduration = 0.5\noutput_step = 0.1\n[initial]\nomega = [0.01, 0.02, 0.03]\n"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("codes")
    m = point_cloud_model(np.random.default_rng(3), N=2, K=2)
    m.save(d / "m.h5")
    m.without_wheels().save(d / "bare.h5")
    broken = point_cloud_model(np.random.default_rng(3), N=2, K=2)
    broken.save(d / "broken.h5")
    import h5py
    with h5py.File(d / "broken.h5", "r+") as f:
        f["/modes/frequency"][0] *= 2          # no longer sqrt(k / m): validate rejects it
    (d / "s.toml").write_text(SHORT)
    (d / "strict.toml").write_text(SHORT.replace("output_step", "check_energy = 1e-300\noutput_step"))
    (d / "a_file").write_text("")
    (d / "sw.toml").write_text('[sweep]\nmodel = "m.h5"\nscenario = "s.toml"\nruns = 3\n'
                               '[[dispersion]]\nparameter = "initial.omega[0]"\ndistribution = "uniform"\n'
                               'low = 0.0\nhigh = 0.01\n')
    from fe2flex.sweep.execute import run_sweep
    from fe2flex.sweep.spec import load_plan
    run_sweep(load_plan(d / "sw.toml"), d / "sw.h5", workers=0)
    return d


#: (command, code) -> (arguments, library function to break or None); "{d}" is the files dir,
#: "{t}" the test's own empty directory, "{o}" an output file in it
CASES = {
    ("build", 0): ([SAMPLES / "di_gennaro.toml", "-o", "{o}"], None),
    ("build", 1): (["{d}/nope.toml", "-o", "{o}"], None),
    ("mount-wheels", 0): (["{d}/bare.h5", SAMPLES / "wheels" / "vscmg_pyramid.toml", "-o", "{o}"], None),
    ("mount-wheels", 1): (["{d}/m.h5", SAMPLES / "wheels" / "vscmg_pyramid.toml", "-o", "{o}"], None),
    ("extract", 0): ([SAMPLES / "calculix" / "beam_hex20r.frd", "-o", "{o}", "-q"], None),
    ("extract", 1): ([SAMPLES / "calculix" / "beam_hex20r.frd", "-o", "{o}", "--modes", "40"], None),
    ("inspect", 0): (["{d}/m.h5"], None),
    ("inspect", 1): (["{d}/nope.h5"], None),
    ("validate", 0): (["{d}/m.h5"], None),
    ("validate", 1): (["{d}/nope.h5"], None),
    ("validate", 2): (["{d}/broken.h5"], None),
    ("simulate", 0): (["{d}/m.h5", "-s", "{d}/s.toml", "--check"], None),
    ("simulate", 1): (["{d}/m.h5", "-s", "{d}/nope.toml"], None),
    ("simulate", 2): (["{d}/m.h5", "-s", "{d}/strict.toml", "--check"], None),
    ("demo", 1): (["--out-dir", "{d}/a_file"], None),
    ("linearize", 0): (["{d}/m.h5", "-o", "{o}", "-q"], None),
    ("linearize", 1): (["{d}/m.h5", "-o", "{o}.txt"], None),
    ("export", 0): (["{d}/m.h5", "--to", "42", "-o", "{t}"], None),
    ("export", 1): (["{d}/m.h5", "--to", "42", "-o", "{t}", "--node", "100000"], None),
    ("sweep", 0): (["{d}/sw.toml", "-o", "{o}", "--workers", "0", "-q"], None),
    ("sweep", 1): (["{d}/nope.toml", "-o", "{o}"], None),
    ("sweep-report", 0): (["{d}/sw.h5", "-q"], None),
    ("sweep-report", 1): (["{d}/nope.h5"], None),
}
#: what each command calls that a test can break (for codes 3 and 130)
HOOKS = {"build": "fe2flex.formats.build_spec.model_from_spec",
         "mount-wheels": "fe2flex.formats.build_spec.wheels_from_spec",
         "extract": "fe2flex.extraction.extract",
         "inspect": "fe2flex.summary.format_summary",
         "validate": "fe2flex.h5.validate.validate_file",
         "simulate": "fe2flex.simulation.run.simulate",
         "demo": "fe2flex.cli.demo.demo_model",
         "linearize": "fe2flex.control.linearize",
         "export": "fe2flex.export.body0",
         "sweep": "fe2flex.sweep.execute.run_sweep",
         "sweep-report": "fe2flex.sweep.report.sweep_report"}
#: each command's ordinary arguments, to break it with (3, 130)
ARGS = {"build": CASES[("build", 0)][0], "mount-wheels": CASES[("mount-wheels", 0)][0],
        "extract": CASES[("extract", 0)][0], "inspect": ["{d}/m.h5"], "validate": ["{d}/m.h5"],
        "simulate": CASES[("simulate", 0)][0], "demo": ["--out-dir", "{o}dir"],
        "linearize": CASES[("linearize", 0)][0], "export": CASES[("export", 0)][0],
        "sweep": CASES[("sweep", 0)][0], "sweep-report": ["{d}/sw.h5"]}


def _args(args, d, t):
    return [str(a).replace("{d}", str(d)).replace("{o}", str(t / "out.h5")).replace("{t}", str(t)) for a in args]


def _break(monkeypatch, command, exc):
    module, name = HOOKS[command].rsplit(".", 1)

    def broken(*a, **k):
        raise exc
    monkeypatch.setattr(importlib.import_module(module), name, broken)


def pinned() -> dict:
    """command -> the exit codes the tests here pin for it (demo's 0: test_simulation_demo)."""
    out = {c: {exit_codes.EXIT_INTERNAL, exit_codes.EXIT_INTERRUPTED} for c in COMMANDS}
    for c, code in CASES:
        out[c].add(code)
    out["demo"].add(exit_codes.EXIT_OK)
    return out


@pytest.mark.parametrize("command, code", sorted(CASES))
def test_each_command_exits_with_its_documented_code(command, code, files, tmp_path):
    args, _ = CASES[(command, code)]
    r = run(command, *_args(args, files, tmp_path))
    assert r.exit_code == code, (r.exit_code, r.stdout, r.stderr)
    assert "Traceback" not in r.stdout + r.stderr
    if code == exit_codes.EXIT_ERROR:
        assert_one_line_error(r)
    if code == exit_codes.EXIT_INVALID:
        assert r.stderr.strip().splitlines()[-1].startswith("fe2flex: ")


def test_demo_exits_0(demo_run):
    assert demo_run[0].exit_code == exit_codes.EXIT_OK


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_a_defect_inside_fe2flex_exits_3_in_one_line(command, files, tmp_path, monkeypatch):
    _break(monkeypatch, command, ZeroDivisionError("division by zero"))
    r = run(command, *_args(ARGS[command], files, tmp_path))
    assert r.exit_code == exit_codes.EXIT_INTERNAL == 3, (r.stdout, r.stderr)
    # (demo's progress notes come first)
    assert r.stderr.strip().splitlines()[-1] == (
        "fe2flex: internal error: ZeroDivisionError: division by zero "
        "(a defect in fe2flex; FE2FLEX_DEBUG=1 shows where)")
    assert "Traceback" not in r.stderr
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_ctrl_c_exits_130_in_one_line_and_writes_nothing(command, files, tmp_path, monkeypatch):
    _break(monkeypatch, command, KeyboardInterrupt())
    r = run(command, *_args(ARGS[command], files, tmp_path))
    assert r.exit_code == exit_codes.EXIT_INTERRUPTED == 130
    assert r.stderr.splitlines()[-1] == "fe2flex: interrupted"
    assert "" not in r.stderr.splitlines(), repr(r.stderr)     # click's own Ctrl-C handler printed a blank line
    assert "Traceback" not in r.stderr and "Aborted" not in r.stderr
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


def test_an_interrupted_run_says_when(files, tmp_path, monkeypatch):
    _break(monkeypatch, "simulate", Interrupted(3.25))
    r = run("simulate", files / "m.h5", "-s", files / "s.toml", "--states", tmp_path / "s.h5")
    assert r.exit_code == 130
    assert r.stderr.strip().splitlines()[-1] == "fe2flex: interrupted at t = 3.25 s"
    assert not (tmp_path / "s.h5").exists()


# -- usage errors: one line, exit 1 (not click's 2, which is "checks failed" here)

@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_an_unknown_option_is_one_line_exit_1_pointing_to_help(command):
    r = run(command, "--no-such-flag")
    assert_one_line_error(r, "no such option", "--no-such-flag", f"(see 'fe2flex {command} --help')")
    assert "Usage:" not in r.stderr


def test_a_bad_choice_and_a_missing_argument_are_one_line_exit_1():
    assert_one_line_error(run("extract", SAMPLES / "calculix" / "beam_hex20r.frd", "--units", "foo"),
                          "invalid value for '--units'", "'foo' is not one of 'SI', 'mm-t-s'",
                          "(see 'fe2flex extract --help')")
    assert_one_line_error(run("inspect"), "missing argument 'MODEL_FILE'")
    assert_one_line_error(run("no-such-command"), "no such command 'no-such-command'", "(see 'fe2flex --help')")


def _required(command):
    cmd = cli.get_command(None, command)
    return cmd, [p for p in cmd.params if p.required]


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_required_option_is_enforced(command, tmp_path):
    # click >= 8.2 does not enforce `required` on an option given default=None:
    # leave out each required parameter in turn, with every other one present
    cmd, required = _required(command)
    for n, left_out in enumerate(required):
        args = []
        for m, p in enumerate(required):
            if p.param_type_name == "argument" and (m < n or left_out.param_type_name == "option"):
                args.append(str(tmp_path / p.name))   # arguments after a left-out one go too
            elif p.param_type_name == "option" and p is not left_out:
                value = p.type.choices[0] if isinstance(p.type, click.Choice) else str(tmp_path / "x")
                args += [p.opts[0], value]
        r = run(command, *args)
        name = left_out.human_readable_name if left_out.param_type_name == "argument" else left_out.opts[0]
        assert_one_line_error(r, "missing", name)


def test_build_and_mount_wheels_require_an_output():
    assert {p.opts[0] for p in _required("build")[1] if p.param_type_name == "option"} == {"-o"}
    assert {p.opts[0] for p in _required("mount-wheels")[1] if p.param_type_name == "option"} == {"-o"}


# -- the library's keyword becomes the flag the user typed

@pytest.mark.parametrize("keyword, flag", [("max_frequency", "--max-frequency"), ("damping_ratio", "--damping-ratio"),
                                           ("mode_fields", "--mode-field"), ("surface", "--no-surface")])
def test_a_parameter_error_names_the_flag_not_the_keyword(keyword, flag, tmp_path, monkeypatch):
    _break(monkeypatch, "extract", ParameterError(keyword, "below the first mode (83.5 Hz)"))
    r = run("extract", SAMPLES / "calculix" / "beam_hex20r.frd", "-o", tmp_path / "o.h5")
    assert r.stderr.strip() == f"fe2flex: error: {flag}: below the first mode (83.5 Hz)"
    assert r.exit_code == 1


def test_a_flag_named_by_the_library_passes_through_unchanged(tmp_path):
    # the pipeline's own messages that already name the flag (until they are in API terms)
    r = run("extract", SAMPLES / "calculix" / "beam_hex20r.frd", "-o", tmp_path / "o.h5", "--max-frequency", "-1")
    assert_one_line_error(r, "--max-frequency")
    assert "max_frequency" not in r.stderr


# -- the README says what the tests pin

def _readme_table(heading: str) -> list[list[str]]:
    """The rows (cells stripped, header left out) of the first table after the
    line ``heading`` of README.md."""
    lines = (ROOT / "README.md").read_text().splitlines()
    start = lines.index(heading)
    table = []
    for line in lines[start + 1:]:
        if line.startswith("|"):
            table.append([c.strip() for c in line.strip().strip("|").split("|")])
        elif table:
            break
    return table[2:]   # without the header and the |---| line


def test_readme_exit_code_table_is_the_one_the_tests_pin():
    rows = _readme_table("### Exit codes")
    codes = {int(r[0]): r for r in rows}
    module = {v for k, v in vars(exit_codes).items() if k.startswith("EXIT_")}
    assert set(codes) == module == {0, 1, 2, 3, 130}
    for code, row in codes.items():
        listed = set(re.findall(r"`(?:fe2flex )?([a-z-]+)", row[2])) if row[2] != "every command" else set(COMMANDS)
        assert listed == {c for c, got in pinned().items() if code in got}, (code, row)


def test_readme_command_table_lists_every_command_and_only_real_options():
    rows = _readme_table("### Commands")
    named = {}
    for r in rows:
        m = re.match(r"`fe2flex ([a-z-]+)", r[0])
        assert m, r
        named[m.group(1)] = " ".join(r)
    assert set(named) == set(COMMANDS) == set(cli.list_commands(None))
    for command, text in named.items():
        cmd = cli.get_command(None, command)
        opts = {o for p in cmd.params for o in getattr(p, "opts", [])} | {"--help", "-h"}
        for flag in re.findall(r"(?<![\w-])(--?[a-z][a-z-]*)", text):
            assert flag in opts, (command, flag)


def test_a_library_keyword_inside_the_message_is_written_as_its_flag(tmp_path):
    # the library's refusal names allow_rigid; the user can only type --allow-rigid
    r = run("extract", SAMPLES / "calculix" / "beam_hex20r.frd", "-o", tmp_path / "o.h5", "--max-frequency", "1")
    assert_one_line_error(r, "--max-frequency: 1.0 Hz is below the first flexible mode", "(--allow-rigid)")
    assert "allow_rigid" not in r.stderr and not (tmp_path / "o.h5").exists()


def test_bad_study_lists_are_refused_before_the_run(files, monkeypatch):
    _break(monkeypatch, "simulate", AssertionError("the run started"))
    assert_one_line_error(run("simulate", files / "m.h5", "-s", files / "s.toml", "--truncation", "1,x"),
                          "--truncation", "'x'")
    assert_one_line_error(run("simulate", files / "m.h5", "-s", files / "s.toml", "--compare", "full,stiff"),
                          "--compare", "'stiff'")
