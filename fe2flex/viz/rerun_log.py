"""A simulation run as a rerun recording (.rrd): time series, the body's attitude,
the deformed surface and the wheel axes, on the simulation-time timeline.

Open the file with the rerun viewer (``pip install rerun-sdk`` provides the
``rerun`` command)::

    rerun OUT.rrd

The only module of fe2flex that imports rerun (written against rerun-sdk 0.41,
whose logging API changes between releases). Entities, all on the duration
timeline ``sim_time`` (s) unless marked static:

- ``state/omega`` (3 series, rad/s, body), ``state/quaternion`` (4 series,
  [w, x, y, z], body to inertial), ``state/eps/{i}`` (one per mode),
  ``state/gimbal_angle/{j}`` (rad), ``state/wheel_speed/{j}`` (rad/s),
  ``inputs/gimbal_torque/{j}``, ``inputs/spin_torque/{j}`` (N m);
- ``diagnostics/energy``, ``diagnostics/work`` (J) and the relative drifts
  ``diagnostics/drift/angular_momentum``, ``.../linear_momentum``,
  ``.../energy_balance`` (E - E0 - W), see ``relative_drift``;
- ``world/body``: Transform3D, the attitude and the position of O (inertial);
- ``world/body/surface``: the deformed surface (Mesh3D) at a subsample of the
  output times, displacements magnified by the scale in
  ``info/displacement_scale`` (static scalar) and ``info/log`` (text);
- ``world/body/wheels/spin``: the spin axes s_j(gamma_j) at every output time,
  ``world/body/wheels/gimbal`` (static): the gimbal axes (Arrows3D, body frame).
"""
from __future__ import annotations

import numpy as np
import rerun as rr

from ..atomic import atomic_path
from ..model import FlexModel
from ..simulation.trajectory import Trajectory

TIMELINE = "sim_time"
# The default magnification makes the largest displacement of the run this
# fraction of the structure's characteristic length: visible, not grotesque.
VISIBLE_FRACTION = 0.05
ARROW_FRACTION = 0.15  # wheel-axis arrow length over the characteristic length
MAX_MESH_FRAMES = 100
_TIME_CHUNK = 256  # samples per block when scanning surface displacements


def relative_drift(x: np.ndarray) -> np.ndarray:
    """|x(t) - x(t0)| / max_t |x(t)| for a scalar (nt,) or vector (nt, 3) history;
    the denominator falls back to 1 when x is identically zero."""
    x = np.asarray(x, dtype=float)
    x = x.reshape(len(x), -1)
    ref = float(np.max(np.linalg.norm(x, axis=1), initial=0.0)) or 1.0
    return np.linalg.norm(x - x[0], axis=1) / ref


def energy_balance_drift(energy: np.ndarray, work: np.ndarray) -> np.ndarray:
    """(E - E0 - W) / max_t |E| (MODEL.md section 6), 1 as denominator if E = 0."""
    e = np.asarray(energy, dtype=float)
    ref = float(np.max(np.abs(e), initial=0.0)) or 1.0
    return (e - e[0] - np.asarray(work, dtype=float)) / ref


def quaternion_xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    """Our scalar-first [w, x, y, z] quaternions (n, 4) as rerun's scalar-last [x, y, z, w]."""
    return np.asarray(q_wxyz, dtype=float)[:, [1, 2, 3, 0]]


def spin_axes(model: FlexModel, gimbal_angle: np.ndarray) -> np.ndarray:
    """s_j(gamma_j) = cos(gamma_j) s0_j + sin(gamma_j) t0_j (MODEL.md section 1),
    (nt, K, 3) body components, for gimbal angles (nt, K) rad."""
    w = model.wheels
    c, s = np.cos(gimbal_angle)[..., None], np.sin(gimbal_angle)[..., None]
    return c * w.spin_axis + s * w.transverse_axis


def max_surface_displacement(model: FlexModel, eps: np.ndarray) -> float:
    """Largest |u| = |sum_i eps_i phi_i| over the surface points and all times, m
    (0 without a surface or modes); scanned in blocks to bound memory."""
    if model.surface is None or model.n_modes == 0 or len(eps) == 0:
        return 0.0
    phi = model.surface.mode_shapes
    top = 0.0
    for k in range(0, len(eps), _TIME_CHUNK):
        u = np.einsum("ti,ipc->tpc", eps[k:k + _TIME_CHUNK], phi)
        top = max(top, float(np.sqrt(np.max(np.einsum("tpc,tpc->tp", u, u), initial=0.0))))
    return top


def mesh_frame_indices(nt: int, max_frames: int = MAX_MESH_FRAMES) -> np.ndarray:
    """Output-time indices at which the surface is drawn: at most ``max_frames``,
    evenly spread, first and last included."""
    if nt == 0:
        return np.zeros(0, dtype=int)
    return np.unique(np.linspace(0, nt - 1, min(nt, max(max_frames, 1))).round().astype(int))


def characteristic_length(model: FlexModel) -> float:
    """The surface's characteristic length, else the wheels' spread, else 1 m."""
    if model.surface is not None and model.surface.characteristic_length > 0:
        return model.surface.characteristic_length
    if model.n_wheels > 1:
        spread = float(np.max(np.ptp(model.wheels.position, axis=0)))
        if spread > 0:
            return spread
    return 1.0


def _series(rec, path, t, values, names=None) -> None:
    """One entity of 1..n scalar series, all samples in one send_columns call."""
    values = np.asarray(values, dtype=float)
    if names:
        rec.log(path, rr.SeriesLines(names=names), static=True)
    rec.send_columns(path, indexes=[rr.TimeColumn(TIMELINE, duration=t)],
                     columns=rr.Scalars.columns(scalars=values))


def _log_time_series(rec, traj: Trajectory) -> None:
    t = traj.time
    _series(rec, "state/omega", t, traj.omega, ["omega_x", "omega_y", "omega_z"])
    _series(rec, "state/quaternion", t, traj.quaternion, ["w", "x", "y", "z"])
    for i in range(traj.eps.shape[1]):
        _series(rec, f"state/eps/{i}", t, traj.eps[:, i])
    for name, hist in (("state/gimbal_angle", traj.gimbal_angle), ("state/wheel_speed", traj.wheel_speed),
                       ("inputs/gimbal_torque", traj.gimbal_torque), ("inputs/spin_torque", traj.spin_torque)):
        for j in range(hist.shape[1]):
            _series(rec, f"{name}/{j}", t, hist[:, j])
    _series(rec, "diagnostics/energy", t, traj.energy)
    _series(rec, "diagnostics/work", t, traj.work)
    _series(rec, "diagnostics/drift/angular_momentum", t, relative_drift(traj.angular_momentum))
    _series(rec, "diagnostics/drift/linear_momentum", t, relative_drift(traj.linear_momentum))
    _series(rec, "diagnostics/drift/energy_balance", t, energy_balance_drift(traj.energy, traj.work))


def _log_body(rec, traj: Trajectory) -> None:
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    # A Transform3D maps child (body) coordinates into the parent (world):
    # exactly A(q) and R, with the quaternion reordered to rerun's xyzw.
    rec.send_columns("world/body", indexes=[rr.TimeColumn(TIMELINE, duration=traj.time)],
                     columns=rr.Transform3D.columns(translation=traj.position,
                                                    quaternion=quaternion_xyzw(traj.quaternion)))


def _log_surface(rec, traj: Trajectory, model: FlexModel, scale: float, idx: np.ndarray) -> None:
    surf = model.surface
    # Static triangles, time-varying vertices: static data would shadow the
    # temporal positions if both were static.
    rec.log("world/body/surface", rr.Mesh3D.from_fields(triangle_indices=surf.triangles,
                                                         albedo_factor=[170, 180, 200, 255]), static=True)
    ns = len(surf.points)
    u = np.einsum("ti,ipc->tpc", traj.eps[idx], surf.mode_shapes) if model.n_modes else 0.0
    verts = np.broadcast_to(surf.points + scale * u, (len(idx), ns, 3))
    rec.send_columns("world/body/surface", indexes=[rr.TimeColumn(TIMELINE, duration=traj.time[idx])],
                     columns=rr.Mesh3D.columns(vertex_positions=verts.reshape(-1, 3)).partition([ns] * len(idx)))


def _log_wheels(rec, traj: Trajectory, model: FlexModel, length: float) -> None:
    w, K, nt = model.wheels, model.n_wheels, traj.n_samples
    labels = [f"{k} {j}" for j, k in enumerate(w.kind)]
    rec.log("world/body/wheels/gimbal", rr.Arrows3D(vectors=length * w.gimbal_axis, origins=w.position,
                                                   colors=[200, 120, 40], labels=labels), static=True)
    s = length * spin_axes(model, traj.gimbal_angle)
    origins = np.broadcast_to(w.position, (nt, K, 3))
    rec.send_columns("world/body/wheels/spin", indexes=[rr.TimeColumn(TIMELINE, duration=traj.time)],
                     columns=rr.Arrows3D.columns(vectors=s.reshape(-1, 3),
                                                 origins=origins.reshape(-1, 3)).partition([K] * nt))


def default_displacement_scale(model: FlexModel, max_displacement: float) -> float:
    """VISIBLE_FRACTION * characteristic length / largest displacement of the run
    (m, see max_surface_displacement), 1 when nothing moves."""
    if max_displacement <= 0:
        return 1.0
    return VISIBLE_FRACTION * characteristic_length(model) / max_displacement


def write_rrd(traj: Trajectory, model: FlexModel, path, displacement_scale: float | None = None,
              application_id: str = "fe2flex", max_mesh_frames: int = MAX_MESH_FRAMES) -> float | None:
    """Write ``traj`` (a run of ``model``) as a rerun recording at ``path``,
    atomically (saved under a temporary name, flushed and closed, then renamed).

    ``displacement_scale`` magnifies the surface displacements (default
    ``default_displacement_scale``); the surface is drawn at most
    ``max_mesh_frames`` times. Returns the scale used, None without a surface.
    Open the result with ``rerun OUT.rrd``.
    """
    scale, top = None, max_surface_displacement(model, traj.eps)
    if model.surface is not None:
        scale = (float(displacement_scale) if displacement_scale is not None
                 else default_displacement_scale(model, top))
    with atomic_path(path) as tmp:
        rec = rr.RecordingStream(application_id)
        rec.save(tmp)
        try:
            rec.send_recording_name(f"{model.source or 'model'} ({traj.hypotheses}, {traj.formulation})")
            _log_time_series(rec, traj)
            _log_body(rec, traj)
            if model.n_wheels:
                _log_wheels(rec, traj, model, ARROW_FRACTION * characteristic_length(model))
            if scale is not None and traj.n_samples:
                idx = mesh_frame_indices(traj.n_samples, max_mesh_frames)
                _log_surface(rec, traj, model, scale, idx)
                rec.log("info/displacement_scale", rr.Scalars(scale), static=True)
                rec.log("info/log", rr.TextLog(
                    f"surface displacements drawn x{scale:.4g} (largest |u| over the run "
                    f"{top:.4g} m, characteristic length "
                    f"{characteristic_length(model):.4g} m)", level="INFO"), static=True)
        finally:
            # The file sink writes from a background thread: flush, then close the
            # file (footer included) before atomic_path renames it.
            rec.flush()
            rec.disconnect()
    return scale
