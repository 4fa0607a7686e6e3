"""What `fe2flex simulate` reports: every number of a run in one JSON-ready dict,
and its readable form for the terminal. No I/O here."""
from __future__ import annotations

import numpy as np

from ..dynamics.kinematics import quaternion_conjugate, quaternion_product
from .diagnostics import conservation_checks, linear_range


def run_report(model, scenario, traj) -> dict:
    """The figures of one run: model sizes, scenario, the three conservation
    checks (drift, threshold, pass), the linear-range check, cost, warnings."""
    sc = scenario.fitted(model)
    loaded = any(i.load in ("force", "torque") for i in sc.inputs)
    checks = conservation_checks(traj, model, sc.check_momentum, sc.check_energy, external_loads=loaded)
    lin = linear_range(traj, model, sc.linear_range)
    warnings = []
    if lin is not None and lin.exceeded:
        warnings.append(lin.message())
    # what the integrator says of its choice and scheme ("auto: ...", "stiff: ...",
    # docs/theory.md §9) is a note of the run, not a warning
    notes = [m for m in traj.info.get("messages", []) if m and m.startswith(("auto:", "stiff:"))]
    for m in traj.info.get("messages", []):
        if m and "success" not in m.lower() and m not in notes:
            warnings.append(f"integrator: {m}")
    return {
        "model": {"source": model.source, "n_modes": model.n_modes, "n_wheels": model.n_wheels,
                  "mass": model.mass},
        "scenario": sc.to_dict(),
        "run": {"hypotheses": traj.hypotheses, "formulation": traj.formulation,
                "integrator": traj.info.get("integrator"), "integrator_notes": notes,
                "duration": float(traj.time[-1]),
                "n_samples": traj.n_samples, "n_rhs": traj.n_rhs, "wall_time": traj.wall_time,
                "rhs_per_second": traj.n_rhs / traj.wall_time if traj.wall_time > 0 else None},
        "checks": [c.to_dict() for c in checks],
        "passed": all(c.passed is not False for c in checks),
        "linear_range": None if lin is None else lin.to_dict(),
        "final": {"omega": traj.omega[-1].tolist(), "quaternion": traj.quaternion[-1].tolist(),
                  "energy": float(traj.energy[-1]), "work": float(traj.work[-1])},
        "manoeuvre": manoeuvre(traj, model),
        "control": traj.info.get("control"),      # a closed loop's figures (closed_loop.control_summary)
        "warnings": warnings,
    }


def manoeuvre(traj, model) -> dict:
    """What the run achieved: the net rotation from the initial to the final
    attitude (angle rad, 0..pi, and its axis in the initial body frame), the
    angle travelled (rad: the integral of |omega| over the samples, trapezoids),
    the final rate (|omega| rad/s), and the peak modal amplitude (the largest
    |eps_i|, its mode, frequency Hz and time s; eps in the model's modal units)."""
    q0, q1 = traj.quaternion[0], traj.quaternion[-1]
    d = quaternion_product(quaternion_conjugate(q0), q1)    # rotation from the initial attitude
    if d[0] < 0:
        d = -d
    vec = float(np.linalg.norm(d[1:]))
    angle = 2.0 * float(np.arctan2(vec, d[0]))
    axis = (d[1:] / vec).tolist() if vec > 0 else [0.0, 0.0, 0.0]
    rate = np.linalg.norm(traj.omega, axis=1)
    out = {"rotation_angle": angle, "rotation_axis": axis,
           "angle_travelled": float(np.trapezoid(rate, traj.time)) if traj.n_samples > 1 else 0.0,
           "final_rate": float(rate[-1]), "peak_rate": float(np.max(rate)),
           "peak_modal_amplitude": None}
    if traj.eps.shape[1]:
        k, i = np.unravel_index(int(np.argmax(np.abs(traj.eps))), traj.eps.shape)
        out["peak_modal_amplitude"] = {"value": float(abs(traj.eps[k, i])), "mode": int(i),
                                       "frequency": float(model.frequency[i]), "time": float(traj.time[k])}
    return out


def _verdict(c: dict) -> str:
    if not c["applies"]:
        return "n/a (not conserved in this run)"
    return "PASS" if c["passed"] else "FAIL"


def format_report(report: dict) -> str:
    """The readable summary of ``run_report`` (plus the studies when present)."""
    r, m = report["run"], report["model"]
    lines = [f"model: {m['source'] or '(no source)'}: N = {m['n_modes']} modes, K = {m['n_wheels']} wheels",
             f"run: {r['duration']:.6g} s, {r['hypotheses']}, {r['formulation']}, {r['integrator']}, "
             f"{r['n_samples']} samples, {r['n_rhs']} RHS evaluations in {r['wall_time']:.3g} s"
             + (f" ({r['rhs_per_second']:.3g}/s)" if r["rhs_per_second"] else ""),
             *(f"integrator: {n}" for n in r.get("integrator_notes", ())),
             "conservation (relative drift over the run, threshold):"]
    for c in report["checks"]:
        lines.append(f"  {c['label']:<11} {c['drift']:10.3e}  (<= {c['threshold']:.1e})  {_verdict(c)}"
                     f"   |error| {c['absolute']:.3e} {c['units']}, scale {c['scale']:.3e}")
    mv = report.get("manoeuvre")
    if mv is not None:
        q = report["final"]["quaternion"]
        ax = ", ".join(f"{x:.3f}" for x in mv["rotation_axis"])
        lines.append(f"manoeuvre: turned {mv['rotation_angle']:.4g} rad ({np.degrees(mv['rotation_angle']):.4g} deg) "
                     f"net about [{ax}] (initial body axes); {mv['angle_travelled']:.4g} rad travelled "
                     f"(integral of |omega|); peak rate {mv['peak_rate']:.3g} rad/s")
        lines.append(f"final: attitude q = [{', '.join(f'{x:.6f}' for x in q)}], rate |omega| = "
                     f"{mv['final_rate']:.3g} rad/s, omega = [{', '.join(f'{x:.3g}' for x in report['final']['omega'])}]"
                     " rad/s")
        pk = mv["peak_modal_amplitude"]
        if pk is not None:
            lines.append(f"peak modal amplitude: |eps_{pk['mode']}| = {pk['value']:.3e} (mode {pk['mode']}, "
                         f"{pk['frequency']:.4g} Hz) at t = {pk['time']:.6g} s")
    if report.get("control"):
        from .closed_loop import format_control
        lines.append(format_control(report["control"]))
    lin = report.get("linear_range")
    if lin is not None:
        lines.append(f"linear range: largest surface displacement {lin['max_displacement']:.3e} m = "
                     f"{100 * lin['max_ratio']:.3g} % of {lin['characteristic_length']:.3g} m "
                     f"(limit {100 * lin['limit']:.0f} %) at t = {lin['time_of_max']:.6g} s")
    if report.get("truncation"):
        lines.append("truncation (first n modes against all of them; cumulative effective-mass fractions x, y, z):")
        lines.append(f"  {'n':>4} {'omega err rad/s':>16} {'relative':>10} {'attitude rad':>13}  "
                     f"{'mass fraction':>20}  {'inertia fraction':>20}")
        for row in report["truncation"]:
            mf = " ".join(f"{x:5.3f}" for x in row["mass_fraction"])
            rf = " ".join(f"{x:5.3f}" for x in row["inertia_fraction"])
            lines.append(f"  {row['n']:>4} {row['omega_error']:16.3e} {row['omega_relative']:10.3e} "
                         f"{row['attitude_error']:13.3e}  {mf:>20}  {rf:>20}")
    if report.get("compare"):
        lines.append("simpler models against the full one:")
        lines.append(f"  {'hypotheses':<15} {'omega err rad/s':>16} {'relative':>10} {'attitude rad':>13}")
        for row in report["compare"]:
            if "error" in row:
                lines.append(f"  {row['hypotheses']:<15} not run: {row['error']}")
            else:
                lines.append(f"  {row['hypotheses']:<15} {row['omega_error']:16.3e} {row['omega_relative']:10.3e} "
                             f"{row['attitude_error']:13.3e}" + (f"  ({row['note']})" if row.get("note") else ""))
    # the report's notes and warnings are not in this text: the CLI puts them on stderr
    lines.append("checks: " + ("all passed" if report["passed"] else "FAILED"))
    return "\n".join(lines)


def jsonable(x):
    """``x`` with numpy scalars and arrays turned into plain Python for json.dump;
    inf and nan become strings (JSON has neither)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if np.isfinite(v) else str(v)
    if isinstance(x, np.integer):
        return int(x)
    return x
