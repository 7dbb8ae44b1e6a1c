"""`ridelab derive` and user-defined model files on the command line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from tests.conftest import run_cli

from ridelab import build_model, load_vehicle
from ridelab.models import load_model

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SEAT = (EXAMPLES / "seat-driver-half-car.toml").read_text(encoding="utf-8")


def test_derive_prints_energies_and_equations(capsys):
    code, out, err = run_cli(capsys, "derive", "palli2022-innova")
    assert code == 0 and err == ""
    assert "T = J_y*theta'**2/2 + m*z'**2/2" in out
    assert "(2) J_y*theta''" in out and "(a**2*k_f + b**2*k_r)*theta" in out


def test_derive_json_matrices_parse_back_to_the_numeric_ones(capsys):
    code, out, _ = run_cli(capsys, "derive", "ctms-bus", "--json", "--polynomial")
    assert code == 0
    data = json.loads(out)
    assert data["coordinates"] == ["body.bounce", "wheel.hop"]
    assert data["inputs"] == ["wheel.road"]
    values = {sp.Symbol(p["symbol"]): p["value"] for p in data["parameters"].values()}
    model = build_model(load_vehicle("ctms-bus"))
    for key in ("M", "C", "K", "Kr", "Cr"):
        parsed = np.array(
            [[float(sp.sympify(x).subs(values)) for x in row] for row in data["matrices"][key]]
        )
        np.testing.assert_allclose(parsed, getattr(model, key), rtol=1e-14)
    roots = np.array([complex(*r) for r in data["roots"]])
    assert len(roots) == 4 and np.all(roots.real < 0)


def test_derive_latex_and_matrices(capsys):
    code, out, _ = run_cli(capsys, "derive", "rao-car", "--latex", "--matrices", "--polynomial")
    assert code == 0
    assert "\\begin{align}" in out and "\\ddot{\\theta}" in out and "K_r &=" in out
    assert "\\det(M s^2 + C s + K)" in out


def test_derive_a_user_model(capsys):
    code, out, _ = run_cli(capsys, "derive", str(EXAMPLES / "seat-driver-half-car.toml"))
    assert code == 0
    assert "(user-defined)" in out and "m_driver*z_driver''" in out


@pytest.mark.parametrize("name", ["seat-driver-half-car", "cab-on-frame-truck"])
def test_analyses_run_unchanged_on_user_models(capsys, tmp_path, name):
    path = str(EXAMPLES / f"{name}.toml")
    code, out, _ = run_cli(capsys, "modes", path, "--json")
    assert code == 0 and json.loads(out)["modes"]
    code, out, err = run_cli(
        capsys, "frf", path, "--output", "front.tire_force", "--speed", "20", "--json"
    )
    assert code == 0, err
    assert json.loads(out)
    code, _, err = run_cli(
        capsys,
        "simulate",
        path,
        "--road",
        "bump:height=30mm,length=0.5m,position=5m",
        "--speed",
        "10m/s",
        "--duration",
        "3",
        "--out",
        str(tmp_path / "run.csv"),
    )
    assert code == 0, err
    code, out, err = run_cli(capsys, "ride", path, "--road", "iso8608:class=B", "--speed", "20")
    assert code == 0, err


def _bad(tmp_path: Path, old: str, new: str) -> str:
    assert old in SEAT
    path = tmp_path / "bad.toml"
    path.write_text(SEAT.replace(old, new, 1), encoding="utf-8")
    return str(path)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('upper = "body.front"', 'upper = "body.frnt"', "'body.frnt' is not a body, a body point"),
        ('lower = "front"\n', 'lower = "wheel"\n', "'wheel' is not a body"),
        ('stiffness = "30 kN/m"', 'stiffness = "30 kN/"', "front.suspension"),
        ('stiffness = "30 kN/m"', 'stiffness = "thirty"', "stiffness"),
        ('stiffness = "30 kN/m"', 'stifness = "30 kN/m"', "did you mean 'stiffness'"),
        ('coordinates = ["hop"]', 'coordinates = ["hopp"]', "did you mean 'hop'"),
        ('mass = "80 kg"', 'mass = "-80 kg"', "must be positive"),
        ('stiffness = "30 kN/m"', 'stiffness = "30 kg"', "front.suspension"),
    ],
)
def test_bad_user_models_give_one_line_and_exit_2(capsys, tmp_path, old, new, message):
    path = _bad(tmp_path, old, new)
    for command in ("check", "modes", "derive"):
        code, out, err = run_cli(capsys, command, path)
        assert code == 2, (command, out)
        assert err.startswith("ridelab: error: ") and err.count("\n") == 1
        assert message in err, err


def test_a_rigid_body_mode_is_reported_not_a_crash(capsys, tmp_path):
    # the driver without the seat cushion: a mass with no restoring element
    text = SEAT[: SEAT.index('name = "seat"')].rstrip().removesuffix("[[connections]]")
    path = tmp_path / "free.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run_cli(capsys, "modes", str(path))
    assert code == 2 and err.count("\n") == 1
    assert "driver.bounce: inertia but no restoring element" in err
    assert "rigid-body mode" in err
    code, out, err = run_cli(capsys, "derive", str(path))  # the equations still exist
    assert code == 0 and "rigid-body mode" in err and "m_driver*z_driver''" in out


def test_a_model_file_where_a_vehicle_is_needed_is_refused(capsys):
    from ridelab import VehicleFileError

    with pytest.raises(VehicleFileError, match="user-defined model"):
        load_vehicle(EXAMPLES / "seat-driver-half-car.toml")
    assert load_model(EXAMPLES / "seat-driver-half-car.toml").n_dof == 5
