"""`fe2flex simulate MODEL.h5 --scenario S.toml [--states OUT.h5] [--rrd OUT.rrd]
[--report OUT.json] [--check] [--truncation LIST] [--compare LIST] [--quiet]`.

Without --scenario the run uses every default of schemas/scenario-v1.json: a 10 s
free drift from rest (it checks that the model loads and integrates; give a
scenario for anything that moves). The summary goes to stdout, notes to stderr.
"""
from __future__ import annotations

import json
from pathlib import Path

import click

from ..atomic import atomic_path
from ..errors import ScenarioError
from ..simulation.report import format_report, jsonable, run_report
from ..simulation.run import simulate
from ..simulation.scenario import default_scenario, load_scenario, scenario_spec
from ..simulation.studies import hypothesis_comparison, mode_counts, parse_list, truncation_study

_path = click.Path(dir_okay=False, path_type=Path)


def run_and_report(model, scenario, truncation=None, compare=None) -> tuple:
    """(trajectory, report) of the scenario on the model, with the studies asked for."""
    traj = simulate(model, scenario)
    report = run_report(model, scenario, traj)
    notes = []
    if truncation:
        counts, skipped = mode_counts(truncation, model.n_modes)
        notes += skipped
        # the scenario's own run is the one with all modes
        report["truncation"] = truncation_study(model, scenario, counts, reference=traj)
    if compare:
        known = scenario_spec()["simulation"].keys["hypotheses"].enum
        hyps = parse_list(compare, "--compare")
        for h in hyps:
            if h not in known:
                raise ScenarioError(f"--compare: {h!r} is not one of {', '.join(known)}")
        ref = traj if scenario.hypotheses == "full" else None
        report["compare"] = hypothesis_comparison(model, scenario, hyps, reference=ref)
    if notes:
        report["notes"] = notes
    return traj, report


def write_outputs(traj, model, report, states=None, rrd=None, report_path=None, scenario_source=""):
    """The optional output files, each written atomically."""
    written = []
    if states is not None:
        from ..h5.states import write_states
        write_states(traj, states, model_source=model.source, scenario=scenario_source)
        written.append(str(states))
    if rrd is not None:
        from ..viz.rerun_log import write_rrd
        write_rrd(traj, model, rrd)
        written.append(str(rrd))
    if report_path is not None:
        report["outputs"] = written + [str(report_path)]
        with atomic_path(report_path) as tmp:
            tmp.write_text(json.dumps(jsonable(report), indent=2) + "\n", encoding="utf-8")
        written.append(str(report_path))
    return written


@click.command("simulate")
@click.argument("model_file", type=click.Path(path_type=Path))
@click.option("-s", "--scenario", type=_path, default=None,
              help="scenario TOML (schemas/scenario.md); default: a 10 s free drift from rest")
@click.option("--states", type=_path, default=None, help="write the time histories (HDF5, schemas/states.md)")
@click.option("--rrd", type=_path, default=None, help="write a rerun recording (open with `rerun OUT.rrd`)")
@click.option("--report", "report_path", type=_path, default=None, help="write every number as JSON")
@click.option("--check", is_flag=True, help="exit with code 2 when a conservation check fails")
@click.option("--truncation", default=None, metavar="LIST",
              help="mode counts to compare with the full set, e.g. 1,2,4,8,all")
@click.option("--compare", default=None, metavar="LIST",
              help="hypotheses to compare with the full model, e.g. full,rigid,no-translation")
@click.option("-q", "--quiet", is_flag=True, help="print nothing but errors")
@click.pass_context
def command(ctx, model_file, scenario, states, rrd, report_path, check, truncation, compare, quiet):
    """Simulate MODEL_FILE under a scenario and report energy and momentum drifts."""
    from .. import load
    from .main import EXIT_INVALID
    model = load(model_file)
    if scenario is None:
        sc = default_scenario()
        if not quiet:
            click.echo("note: no --scenario: running the default 10 s free drift from rest", err=True)
    else:
        sc = load_scenario(scenario)
    traj, report = run_and_report(model, sc, truncation=truncation, compare=compare)
    written = write_outputs(traj, model, report, states, rrd, report_path, scenario_source=sc.source)
    if not quiet:
        click.echo(format_report(report))
        for w in written:
            click.echo(f"wrote {w}")
    if check and not report["passed"]:
        ctx.exit(EXIT_INVALID)
