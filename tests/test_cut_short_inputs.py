"""A Nastran F06 cut short (a copy stopped, a disk full during the run) is refused
naming the file, never read as a run with fewer modes or with a last number cut
("1.545038E-02" read as "1.54"): at the command line one line, exit 1, no model."""
from __future__ import annotations

import numpy as np
import pytest

from fe2flex.errors import ReadError
from fe2flex.readers.nastran.f06 import read_f06

from cli_helpers import assert_one_line_error, run
from nastran_data import case
from nastran_text_writer import write_f06

N_GRIDS, N_MODES = 30, 4


def _vectors():
    """Mode k: a field of grid index and k with no zero entry (Nastran prints an exact 0 as 0.0)."""
    g = np.arange(1, N_GRIDS + 1)[:, None] * np.arange(1, 7)[None, :]
    return np.array([np.sin(0.1 * g + k) + 2.0 for k in range(N_MODES)])


@pytest.fixture
def f06(tmp_path):
    path = tmp_path / "run.f06"
    write_f06(path, np.arange(1, N_GRIDS + 1), _vectors(), (2 * np.pi * np.arange(1, N_MODES + 1)) ** 2,
              rows_per_page=10)
    return path


def _cut(path, at: int):
    text = path.read_bytes()
    path.with_name("cut.f06").write_bytes(text[:at])
    return path.with_name("cut.f06")


def test_the_whole_file_reads_every_mode(f06):
    res = read_f06(f06)
    assert res.modes.mode_numbers.tolist() == [1, 2, 3, 4]
    np.testing.assert_allclose(res.modes.values, _vectors(), rtol=5e-7)      # %15.6E: 7 digits


def test_cut_between_two_eigenvectors_is_refused_not_read_as_fewer_modes(f06):
    # at the page that starts eigenvector 3: eigenvectors 1 and 2 are whole, and the
    # eigenvalue table (printed first) lists 4 modes with their generalized masses
    text = f06.read_text()
    at = text.rindex("\n1 ", 0, text.index("R E A L   E I G E N V E C T O R   N O .          3")) + 1
    with pytest.raises(ReadError) as e:
        read_f06(_cut(f06, at))
    assert str(e.value).startswith(f"{f06.with_name('cut.f06')}: eigenvectors end at mode 2, but the eigenvalue "
                                   f"table lists modes up to 4 (2 more): the F06 is cut short"), str(e.value)


def test_cut_inside_the_last_number_is_refused(f06):
    # the file ends inside the last row's R3: read, "2.123456E+00" would become "2.1"
    text = f06.read_text()
    at = len(text.rstrip("\n")) - 6
    assert text[at - 1] != " " and "E" in text[at - 4:at + 6]
    with pytest.raises(ReadError, match="eigenvector 4 has not the same grids as eigenvector 1"):
        read_f06(_cut(f06, at))


def test_cut_right_after_an_eigenvector_heading_is_refused(f06):
    text = f06.read_text()
    head = "R3\n"
    at = text.index(head, text.index("R E A L   E I G E N V E C T O R   N O .          2")) + len(head)
    with pytest.raises(ReadError, match="eigenvector 2 has no grid rows: the F06 ends early"):
        read_f06(_cut(f06, at))


def test_cut_inside_the_weight_generator_block_is_one_line_at_the_command_line(tmp_path):
    # ha144ds.f06 prints the grid point weight generator before its eigenvectors;
    # a number cut there ("2.015528E" of a line cut short) was a ValueError, exit 3
    src = case("ha144d_freefree", "ha144ds.f06")
    text = src.read_bytes()
    at = text.index(b"E", text.index(b"* ", text.index(b"G R I D   P O I N T   W E I G H T"))) + 1
    (tmp_path / "ha.f06").write_bytes(text[:at] + b"\n")
    (tmp_path / "ha.bdf").write_bytes(case("ha144d_freefree", "ha144ds.bdf").read_bytes())
    out = tmp_path / "ha.h5"
    assert_one_line_error(run("extract", tmp_path / "ha.f06", "-o", out),
                          f"{tmp_path / 'ha.f06'}:", "the grid point weight generator block: cannot read")
    assert not out.exists()


def test_the_shipped_f06_cut_before_its_last_eigenvector_is_one_line_and_no_model(tmp_path):
    src = case("ha144d_freefree", "ha144ds.f06")
    text = src.read_bytes()
    at = text.rindex(b"\n0     HALF-SPAN", 0, text.index(b"R E A L   E I G E N V E C T O R   N O .         21")) + 1
    (tmp_path / "ha.f06").write_bytes(text[:at])
    (tmp_path / "ha.bdf").write_bytes(case("ha144d_freefree", "ha144ds.bdf").read_bytes())
    out = tmp_path / "ha.h5"
    assert_one_line_error(run("extract", tmp_path / "ha.f06", "-o", out),
                          "eigenvectors end at mode 20, but the eigenvalue table lists modes up to 21")
    assert not out.exists()
