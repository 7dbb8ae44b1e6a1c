"""``ridelab report`` and ``ridelab reproduce`` on the command line."""

from __future__ import annotations

import json

import pytest
from tests.conftest import run_cli


def test_report_writes_the_folder_and_prints_where(tiny_figures, tmp_path, capsys):
    out = tmp_path / "bus"
    code, stdout, stderr = run_cli(
        capsys,
        "report",
        "ctms-bus",
        "--out",
        str(out),
        "--duration",
        "2s",
        "--road-duration",
        "1s",
        "--points",
        "12",
    )
    assert code == 0, stderr
    assert str(out / "report.html") in stdout
    assert "[8/8] files" in stderr  # the steps, one line each when not on a terminal
    document = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert document["vehicle"]["model"] == "quarter-car"
    assert document["road_response"]["road"] == "sine:amplitude=10mm,wavelength=5m"
    assert [v["status"] for v in document["published"]["values"]] == ["agrees"] * 4


def test_report_takes_a_road_and_a_speed(tiny_figures, tmp_path, capsys):
    out = tmp_path / "innova"
    code, _, stderr = run_cli(
        capsys,
        "report",
        "palli2022-innova",
        "--out",
        str(out),
        "--road",
        "iso8608:class=B,seed=2",
        "--speed",
        "60km/h",
        "--duration",
        "2s",
        "--road-duration",
        "2s",
        "--points",
        "12",
    )
    assert code == 0, stderr
    road = json.loads((out / "report.json").read_text(encoding="utf-8"))["road_response"]
    assert road["kind"] == "random" and road["speed_km_h"] == pytest.approx(60.0)
    assert road["ride_metrics"]["weighted_acceleration_rms"] > 0


def test_an_undamped_vehicle_has_no_ride_metrics_but_a_report(tiny_figures, tmp_path, capsys):
    out = tmp_path / "rao"
    code, _, stderr = run_cli(capsys, "report", "rao-car", "--out", str(out), "--duration", "2s")
    assert code == 0, stderr
    ride = json.loads((out / "report.json").read_text(encoding="utf-8"))["ride_metrics"]
    assert ride["rows"] == [] and "infinite" in ride["unavailable"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["reproduce", "palli2021", "--out", "{out}"], "known: palli2022"),
        (["reproduce", "palli2022", "--out", "{file}"], "is a file, not a folder"),
        (["report", "--out", "{file}"], "is a file, not a folder"),
        (
            ["report", "--out", "{out}", "--road", "sine:amplitude=1cm", "--speed", "10"],
            "wavelength",
        ),
        (["report", "--out", "{out}", "--road", "sinus:amplitude=1cm", "--speed", "10"], "sinus"),
        (["report", "--out", "{out}", "--road", "sine:amplitude=1cm,wavelength=5m"], "speed"),
        (["report", "no-such-car", "--out", "{out}"], "no-such-car"),
        (["report", "--out", "{out}", "--duration", "0.1s"], "duration"),
        (["report"], "out: missing"),
    ],
)
def test_user_errors_are_one_line_exit_2_and_leave_nothing(tmp_path, capsys, args, message):
    afile = tmp_path / "taken.txt"
    afile.write_text("x")
    argv = [a.format(out=tmp_path / "out", file=afile) for a in args]
    code, _, stderr = run_cli(capsys, *argv)
    assert code == 2
    assert stderr.count("\n") == 1 and stderr.startswith("ridelab: error: ")
    assert message in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken.txt"]
    assert afile.read_text() == "x"
