"""`fe2flex export MODEL.h5 --to 42`: the files read back by a reader written here
from 42's format (the scan order of InitFlexModes in 42's Source/42init.c, the
YAML keys of InitSpacecraft and InitNodes), against numbers summed directly over
a cloud of point masses (docs/theory.md §8.3), not through the exporter's own
mapping. docs/42.md states the mapping; no 42 run is claimed."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import given, settings, strategies as st

from fe2flex.cli.main import cli
from fe2flex.export import body0, write_42
from fe2flex.model import FlexModel, SurfaceMesh

from dynamics_fixtures import cloud_model

REL = 1e-12


# -- a reader of 42's flex file, from the format description ------------------
class FlexReader:
    """Reads lines as 42's fscanf calls do: a title line is taken whole; a value
    line is numbers then the rest of the line, which must not be empty (42's
    '%[^\\n]' after the numbers would otherwise swallow the next line)."""

    def __init__(self, text: str):
        self.lines = text.splitlines()
        self.n = 0

    def title(self) -> str:
        self.n += 1
        return self.lines[self.n - 1]

    def values(self, count: int) -> list[float]:
        line = self.title()
        tokens = line.split()
        assert len(tokens) > count, f"line {self.n}: no text after the {count} numbers: {line!r}"
        return [float(t) for t in tokens[:count]]

    def sparse(self, n_index: int) -> list:
        self.title()
        count = int(self.values(1)[0])
        return [self.values(n_index + 1) for _ in range(count)]


def read_flex(text: str, n_nodes: int) -> dict:
    r = FlexReader(text)
    r.title(), r.title()
    Nf = int(r.values(1)[0])
    r.title()
    x0u0 = np.array([r.values(2) for _ in range(Nf)]).reshape(Nf, 2)
    out = dict(Nf=Nf, x0=x0u0[:, 0], u0=x0u0[:, 1])
    r.title()
    out["joint_psi"], out["joint_theta"] = r.sparse(3), r.sparse(3)
    r.title()
    for key in ("PSI", "THETA"):
        A = np.zeros((n_nodes, 3, Nf))
        for im, inode, ia, v in r.sparse(3):
            A[int(inode), int(ia), int(im)] = v
        out[key] = A
    for key in ("Mf", "Kf", "Cf"):
        A = np.zeros((Nf, Nf))
        for i, k, v in r.sparse(2):
            A[int(i), int(k)] = v
        out[key] = A
    for key in ("Pf", "Hf"):
        r.title()
        out[key] = np.array([r.values(3) for _ in range(Nf)]).reshape(Nf, 3).T
    L = np.zeros((3, 3, Nf))
    for a, b, i, v in r.sparse(3):
        L[int(a), int(b), int(i)] = v
    Nt = np.zeros((3, 3, Nf, Nf))
    for a, b, i, k, v in r.sparse(4):
        Nt[int(a), int(b), int(i), int(k)] = v
    out["L"], out["N"] = L, Nt
    assert r.n == len(r.lines), f"{len(r.lines) - r.n} lines left over"
    return out


# -- the same numbers summed over the point cloud about its mass centre --------
def cloud_sums(cloud):
    m, phi = cloud["m"], cloud["phi"]
    c = m @ cloud["r"] / m.sum()
    r = cloud["r"] - c
    one = np.eye(3)
    J = np.einsum("p,pab->ab", m, np.einsum("pd,pd->p", r, r)[:, None, None] * one - np.einsum("pa,pb->pab", r, r))
    return dict(c=c, J=J, Pf=np.einsum("p,ipa->ai", m, phi), Hf=np.einsum("p,ipa->ai", m, np.cross(r[None], phi)),
                L=np.einsum("p,pa,ipb->abi", m, r, phi), N=np.einsum("p,ipa,kpb->abik", m, phi, phi),
                S=np.einsum("p,ipa->ia", m, np.cross(r[None], phi)),
                G=np.einsum("p,ipab->iab", m, 2 * np.einsum("ipd,pd->ip", phi, r)[:, :, None, None] * one
                            - phi[:, :, :, None] * r[None, :, None, :] - r[None, :, :, None] * phi[:, :, None, :]))


def close(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(np.abs(b).max(), 1e-300)
    assert a.shape == b.shape and np.abs(a - b).max() <= REL * scale, \
        f"{what}: max |difference| {np.abs(a - b).max():.3e} against scale {scale:.3e}"


@pytest.fixture
def cloud_case():
    """A cloud with a non-diagonal modal mass, off its mass centre, and a surface
    made of the cloud's own points (so PSI at a node is phi there)."""
    model, cloud = cloud_model(np.random.default_rng(42), n_points=25, N=4, K=0)
    tri = np.array([[0, 1, 2], [1, 2, 3]])
    model = replace(model, surface=SurfaceMesh(cloud["r"], tri, cloud["phi"]))
    return model, cloud


@given(seed=st.integers(0, 2 ** 31), d=st.lists(st.floats(-3, 3), min_size=3, max_size=3))
@settings(max_examples=25, deadline=None)
def test_moving_to_the_mass_centre_gives_the_point_cloud_sums_about_it(seed, d):
    model, cloud = cloud_model(np.random.default_rng(seed), n_points=9, N=2, K=0)
    d = np.asarray(d)
    model = model.translated(-d)                 # the same spacecraft about O' = O - d ...
    cloud = dict(cloud, r=cloud["r"] + d)        # ... where its points sit at r + d
    want = cloud_sums(cloud)
    close(model.centre_of_mass, want["c"], "centre of mass")
    at_cm = model.translated(model.centre_of_mass)
    assert np.abs(at_cm.first_moment).max() <= 1e-12 * model.mass * (1 + np.abs(want["c"]).max())
    close(at_cm.inertia, want["J"], "J' = J - M(|c|^2 1 - c c^T)")
    close(at_cm.S, want["S"], "S' = S - c x L")
    close(at_cm.G, want["G"], "G' = G - (2 (L.c) 1 - L c^T - c L^T)")
    b = body0(model)
    close(b.Hf, want["Hf"], "Hf = S about the centre")
    close(b.moi, np.diag(want["J"]), "MOI")


def test_flex_file_reads_back_to_the_point_cloud_sums(cloud_case, tmp_path):
    model, cloud = cloud_case
    want = cloud_sums(cloud)
    b = body0(model, points=[3, 17])
    paths = write_42(b, tmp_path, "cloud")
    got = read_flex(paths["flex"].read_text(), n_nodes=2)
    assert got["Nf"] == 4
    close(got["Mf"], model.modal_mass, "Mf = m (full, non-diagonal)")
    close(got["Kf"], model.modal_stiffness, "Kf = k")
    close(got["Cf"], model.modal_damping, "Cf = c")
    close(got["Pf"], want["Pf"], "Pf[:, i] = L_i")
    close(got["Hf"], want["Hf"], "Hf[:, i] = S_i about the mass centre")
    close(got["L"], want["L"], "L[a][b][i] = sum m r_a phi_i,b")
    close(got["N"], want["N"], "N[a][b][i][k] = sum m phi_i,a phi_k,b")
    for n, p in enumerate((3, 17)):
        close(got["PSI"][n], cloud["phi"][:, p, :].T, f"PSI of node {n} = phi at cloud point {p}")
    assert not got["THETA"].any() and not got["joint_psi"] and not got["joint_theta"]
    assert not got["x0"].any() and not got["u0"].any()
    # 42 builds Qf[0][i][k] = N[2][1][i][k] - N[1][2][i][k]: it must be -P_ik,x (the index order)
    Qx = got["N"][2, 1] - got["N"][1, 2]
    close(Qx, -model.P[:, :, 0], "42's Qf from N is -P_ik")


def test_every_line_fits_42s_80_byte_buffers_and_values_carry_a_comment(cloud_case, tmp_path):
    model, _ = cloud_case
    paths = write_42(body0(model.translated([40.0, -30.0, 5.0]), points=[0]), tmp_path, "cloud")
    for path in paths.values():
        lines = path.read_text().splitlines()
        assert max(len(x) for x in lines) < 80, path.name
        assert all(x.strip() for x in lines), f"{path.name}: a blank line (42's title scan needs text)"


def test_sc_block_and_node_file_hold_the_mass_properties_about_the_centre(cloud_case, tmp_path):
    model, cloud = cloud_case
    want = cloud_sums(cloud)
    b = body0(model, points=[5], near=[cloud["r"][11] + 1e-3])
    paths = write_42(b, tmp_path, "cloud")
    sc = yaml.safe_load(paths["sc"].read_text())
    body = sc["Bodies"][0]["Body"]
    assert body["Index"] == 0 and body["Flex File Name"] == "Flex_cloud.txt"
    assert body["Node File Name"] == "Nodes_cloud.yaml"
    assert abs(body["Mass"] - cloud["m"].sum()) <= REL * cloud["m"].sum()
    close(body["MOI"], np.diag(want["J"]), "MOI about the mass centre")
    J = want["J"]
    close(body["POI"], [-J[0, 1], -J[0, 2], -J[1, 2]], "POI as 42 reads them (it negates them)")
    assert body["Pos of CM"] == [0.0, 0.0, 0.0]
    flags = sc["Dynamics Flags"]
    assert flags["Mass Reference Point"] == "REFPT_JOINT" and flags["Flex Active"] is True
    nodes = yaml.safe_load(paths["nodes"].read_text())["Nodes"]
    assert [n["Node"]["Index"] for n in nodes] == [0, 1]
    close(nodes[0]["Node"]["Location"], cloud["r"][5] - want["c"], "node 0 from the mass centre")
    close(nodes[1]["Node"]["Location"], cloud["r"][11] - want["c"], "node 1: the surface point nearest")
    # the step 42 accepts: it exits when pi / sqrt(Kf_ii / Mf_ii) < DTSIM
    w = np.sqrt(np.diag(model.modal_stiffness) / np.diag(model.modal_mass))
    text = paths["sc"].read_text()
    assert f"DTSIM must be <= {np.pi / w.max():.6g} s" in text


def test_rigid_model_exports_with_flex_off(tmp_path):
    m = FlexModel.rigid(80.0, np.diag([5.0, 6.0, 7.0]), first_moment=(8.0, 0.0, 0.0))
    paths = write_42(body0(m), tmp_path, "rigid")
    assert "nodes" not in paths
    sc = yaml.safe_load(paths["sc"].read_text())
    assert sc["Dynamics Flags"]["Flex Active"] is False
    assert sc["Bodies"][0]["Body"]["Node File Name"] == "NONE"
    # moved to the centre (0.1, 0, 0): Iyy, Izz lose M * 0.1^2
    close(sc["Bodies"][0]["Body"]["MOI"], [5.0, 6.0 - 0.8, 7.0 - 0.8], "MOI about the centre")
    assert read_flex(paths["flex"].read_text(), 0)["Nf"] == 0


def test_export_command_writes_the_three_files_and_names_the_step(cloud_case, tmp_path):
    model, _ = cloud_case
    model.save(tmp_path / "sat.h5")
    out = tmp_path / "42"
    out.mkdir()
    res = CliRunner().invoke(cli, ["export", str(tmp_path / "sat.h5"), "--to", "42", "-o", str(out),
                                   "--node", "2", "--node-at", "0,0,0", "--second-order"])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in out.iterdir()) == ["Flex_sat.txt", "Nodes_sat.yaml", "SC_sat_body0.yaml"]
    assert yaml.safe_load((out / "SC_sat_body0.yaml").read_text())["Dynamics Flags"]["2nd Order Flex"] is True
    assert "42 needs DTSIM <=" in res.output


@pytest.mark.parametrize("args, message", [
    (["--node", "99"], "--node: surface point 99 out of range (the surface has 25 points, 0-based)"),
    (["--node-at", "1,2"], "--node-at: '1,2' is not X,Y,Z in metres"),
    (["--node-at", "2000,0,0"], "--node-at: the surface point nearest [2000.0, 0.0, 0.0] m is"),
    (["--name", "x" * 40], "longer than the 39 characters 42 reads"),
])
def test_bad_export_options_are_one_line_and_write_nothing(cloud_case, tmp_path, args, message):
    model, _ = cloud_case
    model.save(tmp_path / "sat.h5")
    out = tmp_path / "42"
    out.mkdir()
    res = CliRunner().invoke(cli, ["export", str(tmp_path / "sat.h5"), "--to", "42", "-o", str(out), *args])
    assert res.exit_code == 1 and message in res.output, res.output
    assert res.output.count("\n") == 1 and "Traceback" not in res.output
    assert list(out.iterdir()) == []


def test_export_into_a_missing_directory_or_from_a_missing_model_is_one_line(tmp_path, cloud_case):
    model, _ = cloud_case
    model.save(tmp_path / "sat.h5")
    res = CliRunner().invoke(cli, ["export", str(tmp_path / "sat.h5"), "--to", "42", "-o", str(tmp_path / "no")])
    assert res.exit_code == 1 and "not a directory" in res.output
    res = CliRunner().invoke(cli, ["export", str(tmp_path / "none.h5"), "--to", "42", "-o", str(tmp_path)])
    assert res.exit_code == 1 and "no such file" in res.output
