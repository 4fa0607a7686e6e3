"""`fe2flex simulate MODEL.h5 --scenario S.toml [--states OUT.h5] [--rrd OUT.rrd]
[--report OUT.json] [--check] [--truncation LIST] [--compare LIST] [--plots DIR] [-q] [--json]`.

Without --scenario the run uses every default of schemas/scenario-v1.json: a 10 s
free drift from rest (it checks that the model loads and integrates; give a
scenario for anything that moves). The summary goes to stdout, notes to stderr.
A model that `fe2flex validate` rejects is refused unless --force is given (then
its problems are warnings on stderr): its dynamics would not mean anything.
"""
from __future__ import annotations

import json
from pathlib import Path

import click

from .options import FILE, checked_model, emit_json, force_option, note, refuse_overwrite, say, summary_options, warn
from .progress import RunProgress


def study_lists(model, truncation=None, compare=None) -> tuple:
    """(mode counts or None, notes, hypotheses) of --truncation and --compare,
    checked against the model: a bad list is refused before anything runs."""
    from ..errors import ScenarioError
    from ..simulation.scenario import scenario_spec
    from ..simulation.studies import mode_counts, parse_list
    counts, notes = mode_counts(truncation, model.n_modes) if truncation else (None, [])
    hyps = parse_list(compare, "--compare") if compare else []
    known = scenario_spec()["simulation"].keys["hypotheses"].enum
    for h in hyps:
        if h not in known:
            raise ScenarioError(f"--compare: {h!r} is not one of {', '.join(known)}")
    return counts, notes, hyps


def run_and_report(model, scenario, studies=(None, [], []), progress=None, histories=None) -> tuple:
    """(trajectory, report) of the scenario on the model, with the studies of
    ``studies`` (study_lists); progress: simulate's callback for the scenario's own
    run; histories: a dict that receives the --compare runs' errors over time (for
    the pictures)."""
    from ..simulation.report import run_report
    from ..simulation.run import simulate
    from ..simulation.studies import hypothesis_comparison, truncation_study
    counts, notes, hyps = studies
    traj = simulate(model, scenario, progress=progress)
    report = run_report(model, scenario, traj)
    if counts is not None:
        # the scenario's own run is the one with all modes
        report["truncation"] = truncation_study(model, scenario, counts, reference=traj)
    if hyps:
        ref = traj if scenario.hypotheses == "full" else None
        report["compare"] = hypothesis_comparison(model, scenario, hyps, reference=ref, histories=histories)
    if notes:
        report["notes"] = notes
    return traj, report


def write_outputs(traj, model, report, states=None, rrd=None, report_path=None, scenario_source="",
                  histories=None, plots=None, name=None):
    """The optional output files, each written atomically; ``plots`` a directory
    for the PNG plots, ``name`` the recording's name."""
    from ..atomic import atomic_path
    from ..simulation.report import jsonable
    written = []
    if states is not None:
        from ..h5.states import write_states
        write_states(traj, states, model_source=model.source, scenario=scenario_source)
        written.append(str(states))
    if rrd is not None:
        from ..viz.rerun_log import write_rrd
        write_rrd(traj, model, rrd, report=report, name=name, histories=histories)
        written.append(str(rrd))
    if plots is not None:
        from ..viz.plots import write_plots
        written += [str(p) for p in write_plots(traj, model, report, plots, histories=histories)]
    if report_path is not None:
        report["outputs"] = written + [str(report_path)]
        with atomic_path(report_path) as tmp:
            tmp.write_text(json.dumps(jsonable(report), indent=2) + "\n", encoding="utf-8")
        written.append(str(report_path))
    return written


@click.command("simulate")
@click.argument("model_file", type=FILE)
@click.option("-s", "--scenario", type=FILE, default=None,
              help="scenario TOML (schemas/scenario.md); default: a 10 s free drift from rest")
@click.option("--states", type=FILE, default=None, help="write the time histories (HDF5, schemas/states.md)")
@click.option("--rrd", type=FILE, default=None, help="write a rerun recording (open with `rerun OUT.rrd`)")
@click.option("--report", "report_path", type=FILE, default=None, help="write every number as JSON")
@click.option("--check", is_flag=True, help="exit with code 2 when a conservation check fails")
@click.option("--truncation", default=None, metavar="LIST",
              help="mode counts to compare with the full set, e.g. 1,2,4,8,all")
@click.option("--compare", default=None, metavar="LIST",
              help="hypotheses to compare with the full model, e.g. full,rigid,no-translation")
@force_option("simulate")
@click.option("--plots", type=click.Path(file_okay=False, path_type=Path), default=None, metavar="DIR",
              help="write PNG plots of the checks and the studies into DIR (needs matplotlib: fe2flex[plots])")
@summary_options
def command(model_file, scenario, states, rrd, report_path, check, truncation, compare, force, plots, quiet,
            as_json):
    """Simulate MODEL_FILE under a scenario and report energy and momentum drifts."""
    from ..errors import ChecksFailed
    from ..simulation.report import format_report, jsonable
    from ..simulation.scenario import default_scenario, load_scenario
    from ..viz.series import recording_name
    refuse_overwrite({"MODEL_FILE": model_file, "--scenario": scenario},
                     {"--states": states, "--rrd": rrd, "--report": report_path})
    if plots is not None:
        from ..viz.plots import require_matplotlib
        require_matplotlib()  # before the run, not after it
    model = checked_model(model_file, force, "simulate")
    studies = study_lists(model, truncation, compare)     # refused before anything is said or run
    if scenario is None:
        sc = default_scenario()
        if not quiet:
            note("note: no --scenario: running the default 10 s free drift from rest")
    else:
        sc = load_scenario(scenario)
    histories = {}
    traj, report = run_and_report(model, sc, studies, progress=RunProgress(quiet), histories=histories)
    kind = f"simulate {Path(scenario).name}" if scenario is not None else "simulate (default free drift)"
    written = write_outputs(traj, model, report, states, rrd, report_path, scenario_source=sc.source,
                            histories=histories, plots=plots, name=recording_name(model_file, kind, traj))
    if as_json:
        emit_json(jsonable(report))
    else:
        say(format_report(report), quiet)
        for w in written:
            say(f"wrote {w}", quiet)
    for n in report.get("notes", []):   # on stderr, after the report they qualify
        if not quiet:
            note(f"note: {n}")
    for w in report["warnings"]:
        warn(w)
    if check and not report["passed"]:
        failed = [c["label"] for c in report["checks"] if c["applies"] and not c["passed"]]
        raise ChecksFailed(f"--check: {', '.join(failed)} drifted over the threshold (see the report above)")
