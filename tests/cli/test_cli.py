"""The command line: outputs, the JSON contract, and one-line errors with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from tests.conftest import run_cli as run

from ridelab import build_model, load_vehicle, modal_analysis


def test_console_script_runs_modes_on_the_default_preset():
    from pathlib import Path

    script = Path(sys.executable).with_name("ridelab")  # the installed console script
    proc = subprocess.run([str(script), "modes"], capture_output=True, text=True, check=True)
    assert "Toyota Innova" in proc.stdout and "bounce" in proc.stdout and "pitch" in proc.stdout


def test_modes_json_contract(capsys):
    code, out, _ = run(capsys, "modes", "rao-car", "--json")
    assert code == 0
    data = json.loads(out)
    assert set(data) == {
        "vehicle",
        "model",
        "stable",
        "proportional_damping",
        "modes",
        "real_eigenvalues",
        "undamped_modes",
    }
    assert data["model"] == "bounce-pitch"
    mode = data["undamped_modes"][0]
    assert set(mode) == {"label", "frequency_rad_s", "frequency_hz", "shape", "node_m"}
    expected = modal_analysis(build_model(load_vehicle("rao-car"))).undamped[0]
    assert mode["frequency_rad_s"] == expected.frequency_rad_s  # full double precision
    assert mode["node_m"] == expected.node
    assert max(abs(v) for v in mode["shape"].values()) == 1.0


def test_damped_modes_json_shapes_are_magnitude_and_phase(capsys):
    code, out, _ = run(capsys, "modes", "--json")
    data = json.loads(out)
    assert code == 0 and data["stable"] and not data["proportional_damping"]
    freqs = [m["natural_frequency_rad_s"] for m in data["modes"]]
    assert freqs == sorted(freqs)
    for mode in data["modes"]:
        assert set(mode) == {
            "label",
            "eigenvalue",
            "natural_frequency_rad_s",
            "natural_frequency_hz",
            "damped_frequency_rad_s",
            "damping_ratio",
            "shape",
        }
        assert mode["eigenvalue"][1] > 0
        magnitudes = [mag for mag, _ in mode["shape"].values()]
        assert max(magnitudes) == pytest.approx(1.0)


def test_models_lists_templates_and_presets(capsys):
    code, out, _ = run(capsys, "models")
    assert code == 0
    for name in (
        "quarter-car",
        "bounce-pitch",
        "half-car",
        "full-car",
        "palli2022-innova",
        "ctms-bus",
    ):
        assert name in out


def test_check_prints_resolved_si_values(capsys, tmp_path):
    path = tmp_path / "q.toml"
    path.write_text(
        'model = "quarter-car"\n[body]\nmass = "0.3 t"\n[wheel]\n'
        'damping = "1.2 kN*s/m"\nunsprung_mass = "40 kg"\ntire_rate = "200 kN/m"\n'
        '[wheel.coil]\nwire_diameter = "12 mm"\nmean_diameter = "110 mm"\n'
        'active_coils = 6.5\nshear_modulus = "79.3 GPa"\n'
    )
    code, out, _ = run(capsys, "check", str(path))
    assert code == 0
    assert "valid quarter-car" in out
    assert "300.0" in out and "1200.0" in out and "coil" in out


WHEEL = "[wheel]\nspring_rate = 1e4\ndamping = 1e3\nunsprung_mass = 40\ntire_rate = 2e5\n"


@pytest.mark.parametrize(
    ("toml", "fragment"),
    [
        ('model = "quarter-car"\n[body]\nmass = 300\n', "[wheel]: missing table"),
        (
            'model = "quarter-car"\n[body]\nmas = 300\n',
            "body.mas: unknown key (did you mean 'mass'?)",
        ),
        ('model = "quarter-car"\n[body\n', "malformed TOML"),
        (
            'model = "quarter-car"\n[body]\nmass = "300 m"\n' + WHEEL,
            "body.mass: '300 m' has the wrong unit",
        ),
        ('model = "quarter-car"\n[body]\nmass = -3\n' + WHEEL, "body.mass: -3 kg must be positive"),
        ('model = "quarter-car"\n[body]\nmass = nan\n' + WHEEL, "body.mass: nan kg must be finite"),
        (
            'model = "quarter-car"\n[body]\nmass = "0 kg"\n' + WHEEL,
            "body.mass: 0 kg must be positive",
        ),
        ('model = "quarter-car"\n[body]\nmass = "heavy"\n' + WHEEL, "cannot read 'heavy'"),
        (
            'model = "quarter-car"\n[body]\nmass = [1]\n' + WHEEL,
            "expected a mass in kg, got an array",
        ),
        (
            'model = "quarter-car"\n[body]\nmass = 300\n[wheel]\nspring_rate = 1\ndamping = 1\n'
            "unsprung_mass = 1\ntire_rate = 1\n[wheel.coil]\nwire_diameter = 0.01\n"
            "mean_diameter = 0.1\nactive_coils = 5\nshear_modulus = 8e10\n",
            "wheel: give either spring_rate or a [wheel.coil] table, not both",
        ),
    ],
)
@pytest.mark.parametrize("command", ["check", "modes"])
def test_bad_files_give_one_line_and_exit_2(capsys, tmp_path, toml, fragment, command):
    path = tmp_path / "bad.toml"
    path.write_text(toml)
    code, out, err = run(capsys, command, str(path))
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ridelab: error: ")
    assert fragment in lines[0]
    assert "Traceback" not in err


def test_unknown_preset_exits_2_through_the_real_entry_point():
    proc = subprocess.run(
        [sys.executable, "-m", "ridelab", "modes", "palli-innova"], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1
    assert "did you mean 'palli2022-innova'" in proc.stderr
    assert "Traceback" not in proc.stderr
