"""The rerun recording of a run: written, then read back with rerun's own RRD reader
(rerun.chunk.RrdReader, rerun-sdk 0.41) to check the entities, sample counts and
the values that carry a convention (quaternion order, magnified surface, spin axes)."""
from __future__ import annotations

from collections import defaultdict
from dataclasses import replace

import numpy as np
import pytest
from rerun.chunk import RrdReader

from fe2flex.simulation.diagnostics import conservation_checks
from fe2flex.viz.rerun_log import TIMELINE, drift_series, mesh_frame_indices, write_rrd
from synthetic_run import SPIN_RATE, make_model, make_trajectory

NT, N, K = 31, 2, 4
MESH_FRAMES = 7
SIDE = 2.0  # plate_surface's side: its characteristic length


class Recording:
    """What an .rrd holds, per entity path: temporal rows (summed over chunks),
    static columns, and the temporal columns as numpy-ready Python lists."""

    def __init__(self, path):
        # store() needs the file's footer (manifest): it fails on a file whose
        # writer was not flushed and closed.
        self.temporal_rows = defaultdict(int)
        self.static = defaultdict(dict)
        self.columns = defaultdict(lambda: defaultdict(list))
        for ch in RrdReader(path).store().stream():
            rb = ch.to_record_batch()
            for name in rb.schema.names:
                if name == "rerun.controls.RowId":
                    continue
                col = rb.column(name)
                if ch.is_static:
                    self.static[ch.entity_path][name] = col.to_pylist()
                elif name == TIMELINE:
                    self.columns[ch.entity_path][name] += list(col.cast("int64").to_numpy())
                else:
                    self.columns[ch.entity_path][name] += col.to_pylist()
            if not ch.is_static:
                assert ch.timeline_names == [TIMELINE], ch.entity_path
                self.temporal_rows[ch.entity_path] += ch.num_rows

    def entities(self):
        return set(self.temporal_rows) | set(self.static)


@pytest.fixture(scope="module")
def run():
    return make_trajectory(nt=NT, n_modes=N, n_wheels=K)


@pytest.fixture(scope="module")
def recorded(run, tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "run.rrd"
    scale = write_rrd(run, make_model(N, K), path, max_mesh_frames=MESH_FRAMES)
    return Recording(path), scale


def test_every_time_series_has_one_sample_per_output_time(recorded):
    rec, _ = recorded
    series = (["/state/omega", "/state/quaternion", "/diagnostics/energy", "/diagnostics/work",
               "/diagnostics/drift/angular_momentum", "/diagnostics/drift/linear_momentum",
               "/diagnostics/drift/energy_balance", "/world/body", "/world/body/wheels/spin"]
              + [f"/state/eps/{i}" for i in range(N)]
              + [f"/state/{q}/{j}" for q in ("gimbal_angle", "wheel_speed") for j in range(K)]
              + [f"/inputs/{q}/{j}" for q in ("gimbal_torque", "spin_torque") for j in range(K)])
    for path in series:
        assert rec.temporal_rows[path] == NT, path


def test_surface_is_drawn_at_the_subsampled_times(recorded, run):
    rec, _ = recorded
    # linspace(0, 30, 7) hits the integers 0, 5, ..., 30: seven distinct frames
    assert rec.temporal_rows["/world/body/surface"] == MESH_FRAMES
    got = np.array(rec.columns["/world/body/surface"][TIMELINE])
    np.testing.assert_allclose(got, run.time[::5] * 1e9, rtol=0, atol=1)  # rerun keeps whole ns
    assert len(rec.static["/world/body/surface"]["Mesh3D:triangle_indices"][0]) == 8  # 3x3 grid


def test_recording_has_the_static_entities(recorded):
    rec, _ = recorded
    for path in ("/world", "/world/body/surface", "/world/body/wheels/gimbal",
                 "/info/displacement_scale", "/info/log"):
        assert path in rec.static, path
    assert rec.static["/state/omega"]["SeriesLines:names"] == [["omega_x", "omega_y", "omega_z"]]


def test_timeline_is_simulation_time_in_seconds(recorded, run):
    rec, _ = recorded
    got = np.array(rec.columns["/state/omega"][TIMELINE])  # duration in whole ns
    np.testing.assert_allclose(got, run.time * 1e9, rtol=0, atol=1)


def test_omega_values_are_the_trajectory_values(recorded, run):
    rec, _ = recorded
    np.testing.assert_array_equal(np.array(rec.columns["/state/omega"]["Scalars:scalars"]), run.omega)


def test_body_transform_quaternion_is_scalar_last_for_rerun(recorded, run):
    rec, _ = recorded
    q = np.array(rec.columns["/world/body"]["Transform3D:quaternion"])[:, 0, :]
    # the synthetic spin about z: rerun's [x, y, z, w] = [0, 0, sin(w t/2), cos(w t/2)]
    half = 0.5 * SPIN_RATE * run.time
    want = np.stack([0 * half, 0 * half, np.sin(half), np.cos(half)], axis=1)
    np.testing.assert_allclose(q, want, atol=1e-7)  # rerun stores float32
    t = np.array(rec.columns["/world/body"]["Transform3D:translation"])[:, 0, :]
    np.testing.assert_allclose(t, run.position, rtol=1e-6, atol=1e-7)


def test_surface_vertices_are_points_plus_scaled_displacement(recorded, run):
    rec, scale = recorded
    verts = np.array(rec.columns["/world/body/surface"]["Mesh3D:vertex_positions"])  # (7, 9, 3)
    model = make_model(N, K)
    idx = mesh_frame_indices(NT, MESH_FRAMES)
    pts = model.surface.points
    # plate_surface's mode i bends the plate as z = (x/side)^(i+1)
    z = sum(run.eps[idx, i][:, None] * (pts[:, 0] / SIDE) ** (i + 1) for i in range(N))
    np.testing.assert_allclose(verts[:, :, :2], np.broadcast_to(pts[:, :2], (len(idx), 9, 2)), atol=1e-6)
    np.testing.assert_allclose(verts[:, :, 2], scale * z, rtol=1e-6, atol=1e-7)


def test_default_scale_shows_the_largest_displacement_as_5_percent_of_the_size(tmp_path):
    run = make_trajectory(nt=NT, n_modes=1, n_wheels=K)
    # one mode with tip displacement 1: the largest |u| of the run is max |eps_0|
    scale = write_rrd(run, make_model(1, K), tmp_path / "r.rrd")
    assert scale == pytest.approx(0.05 * SIDE / np.max(np.abs(run.eps[:, 0])), rel=1e-12)
    rec = Recording(tmp_path / "r.rrd")
    assert rec.static["/info/displacement_scale"]["Scalars:scalars"] == [[scale]]
    assert f"x{scale:.4g}" in rec.static["/info/log"]["TextLog:text"][0][0]
    assert rec.temporal_rows["/world/body/surface"] == NT  # fewer times than the default cap


def test_given_scale_is_used(tmp_path):
    scale = write_rrd(make_trajectory(nt=5), make_model(N, K), tmp_path / "r.rrd", displacement_scale=3.0)
    assert scale == 3.0
    assert Recording(tmp_path / "r.rrd").static["/info/displacement_scale"]["Scalars:scalars"] == [[3.0]]


def test_spin_arrows_turn_with_the_gimbal_angle(recorded, run):
    rec, _ = recorded
    vec = np.array(rec.columns["/world/body/wheels/spin"]["Arrows3D:vectors"])  # (nt, K, 3)
    assert vec.shape == (NT, K, 3)
    # wheel 0: g = x, s0 = z, t0 = g x s0 = -y, so s(gamma) = cos(gamma) z - sin(gamma) y;
    # arrow length 0.15 * characteristic length (rerun_log.ARROW_FRACTION)
    g = run.gimbal_angle[:, 0]
    want = 0.15 * SIDE * np.stack([0 * g, -np.sin(g), np.cos(g)], axis=1)
    np.testing.assert_allclose(vec[:, 0, :], want, atol=1e-7)
    origins = np.array(rec.columns["/world/body/wheels/spin"]["Arrows3D:origins"])
    np.testing.assert_allclose(origins[-1], make_model(N, K).wheels.position, atol=1e-7)


def test_conserving_run_logs_zero_drift(recorded):
    rec, _ = recorded
    for q in ("angular_momentum", "linear_momentum", "energy_balance"):
        assert np.all(np.array(rec.columns[f"/diagnostics/drift/{q}"]["Scalars:scalars"]) == 0.0), q


def test_drift_curves_peak_at_the_drift_the_report_judges(tmp_path):
    model = make_model(N, K)
    run = make_trajectory(nt=NT, n_modes=N, n_wheels=K)
    H = run.angular_momentum + np.outer(np.linspace(0, 1e-6, NT), [1.0, -2.0, 0.5])
    run = replace(run, angular_momentum=H, linear_momentum=run.linear_momentum * (1 + 1e-7 * run.time[:, None]),
                  energy=run.energy + 1e-5 * np.sin(run.time), work=run.work + 2e-6 * run.time)
    write_rrd(run, model, tmp_path / "r.rrd")
    rec = Recording(tmp_path / "r.rrd")
    checks = {c.name: c for c in conservation_checks(run, model, 1e-9, 1e-8)}
    for curve, check in (("angular_momentum", "angular_momentum"), ("linear_momentum", "linear_momentum"),
                         ("energy_balance", "energy")):
        got = np.array(rec.columns[f"/diagnostics/drift/{curve}"]["Scalars:scalars"])[:, 0]
        assert got.shape == (NT,)
        assert np.max(np.abs(got)) == pytest.approx(checks[check].drift, rel=1e-12), curve
        assert checks[check].drift > 0, curve


def test_energy_balance_curve_is_unbalanced_energy_over_the_energy_scale():
    # E rises by 3 J while only 1 J of work is done: 2 J unaccounted; the scale
    # is max_t max(E, |W|) = 13 J (fe2flex.simulation.diagnostics)
    run = replace(make_trajectory(nt=3), energy=np.array([10.0, 11.0, 13.0]), work=np.array([0.0, 1.0, 1.0]))
    np.testing.assert_allclose(drift_series(run, make_model())["energy_balance"], [0.0, 0.0, 2.0 / 13.0])


def test_model_without_surface_records_no_mesh(tmp_path):
    scale = write_rrd(make_trajectory(nt=5, n_modes=N, n_wheels=K),
                      make_model(N, K, surface=False), tmp_path / "r.rrd")
    assert scale is None
    rec = Recording(tmp_path / "r.rrd")
    assert "/world/body/surface" not in rec.entities()
    assert "/info/displacement_scale" not in rec.entities()
    assert rec.temporal_rows["/world/body/wheels/spin"] == 5


def test_rigid_run_without_wheels_records_attitude_only(tmp_path):
    write_rrd(make_trajectory(nt=5, n_modes=0, n_wheels=0), make_model(0, 0), tmp_path / "r.rrd")
    rec = Recording(tmp_path / "r.rrd")
    assert rec.temporal_rows["/world/body"] == 5
    assert rec.temporal_rows["/world/body/surface"] == 5  # undeformed, but drawn
    assert not any(p.startswith(("/state/eps", "/world/body/wheels")) for p in rec.entities())


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "r.rrd"
    write_rrd(make_trajectory(nt=5), make_model(N, K), path)
    before = path.read_bytes()
    bad = replace(make_trajectory(nt=5), gimbal_angle=np.zeros((5, K + 1)))  # one wheel too many
    with pytest.raises(ValueError):
        write_rrd(bad, make_model(N, K), path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["r.rrd"]


def test_recording_carries_a_viewer_layout(tmp_path):
    write_rrd(make_trajectory(nt=5), make_model(N, K), tmp_path / "r.rrd", application_id="demo-app")
    reader = RrdReader(tmp_path / "r.rrd")
    assert [r.application_id for r in reader.recordings()] == ["demo-app"]
    assert [b.application_id for b in reader.blueprints()] == ["demo-app"]


def test_a_series_shorter_than_the_time_axis_is_refused_not_dropped(tmp_path):
    # rerun's default is to warn and skip data it cannot log; write_rrd makes it raise
    run = make_trajectory(nt=6)
    bad = replace(run, energy=run.energy[:-1], work=run.work[:-1])
    with pytest.raises(ValueError, match="same length"):
        write_rrd(bad, make_model(N, K, surface=False), tmp_path / "r.rrd")
    assert list(tmp_path.iterdir()) == []
