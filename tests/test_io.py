"""Atomic result files: whole or absent, normal permissions, one-line errors."""

from __future__ import annotations

import os
import stat

import numpy as np
import pandas as pd
import pytest
from tests.conftest import run_cli

from ridelab import ParameterError
from ridelab._io import atomic_write, umask, write_table


def test_a_written_file_has_the_permissions_of_a_normal_one(tmp_path):
    normal = tmp_path / "normal.txt"
    normal.write_text("x")
    frame = pd.DataFrame({"a": np.arange(3.0)})
    for name in ("t.csv", "t.parquet"):
        path = write_table(frame, tmp_path / name)
        assert stat.S_IMODE(path.stat().st_mode) == stat.S_IMODE(normal.stat().st_mode)
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask()
    assert not list(tmp_path.glob(".*.tmp"))


def test_a_failing_writer_leaves_nothing(tmp_path):
    def fail(temporary):
        with open(temporary, "w") as handle:
            handle.write("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        atomic_write(tmp_path / "out.csv", fail)
    assert list(tmp_path.iterdir()) == []


def test_bad_targets_are_one_line_parameter_errors(tmp_path):
    (tmp_path / "folder.csv").mkdir()
    frame = pd.DataFrame({"a": [1.0]})
    with pytest.raises(ParameterError, match=r"out: '.*folder\.csv' is a folder; give a file"):
        write_table(frame, tmp_path / "folder.csv")
    with pytest.raises(ParameterError, match="does not exist"):
        write_table(frame, tmp_path / "none" / "t.csv")
    if os.geteuid() != 0:  # root writes anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        with pytest.raises(ParameterError, match="cannot write in"):
            write_table(frame, locked / "t.csv")


def test_a_figure_over_a_folder_is_one_line_exit_2(tmp_path, capsys):
    (tmp_path / "bode.png").mkdir()
    code, _, err = run_cli(
        capsys, "frf", "--input", "road", "--output", "body.bounce", "--speed", "50km/h",
        "--plot", str(tmp_path / "bode.png"),
    )  # fmt: skip
    assert code == 2 and "is a folder" in err and len(err.strip().splitlines()) == 1, err
