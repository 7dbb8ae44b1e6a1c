"""``identify_command`` on a fresh Typer app, and the data-file reader."""

from __future__ import annotations

import json
import sys

import pytest
import typer

from ridelab import ParameterError, RidelabError
from ridelab.cli._identify import identify_command, parse_unknown
from ridelab.design import Eigenvalue, FrfPoint, Mode, read_modal_data

PALLI = """\
[[eigenvalue]]
label = "bounce"
real = -1.4145
imag = 3.516

[[eigenvalue]]
label = "pitch"
real = -6.7998
imag = 7.366
"""


def app() -> typer.Typer:
    application = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    application.command("identify")(identify_command)

    @application.callback()
    def _group() -> None:
        """Keep ``identify`` a subcommand."""

    return application


def run(capsys, *args: str) -> tuple[int, str, str]:
    """Run as ``ridelab.cli.main`` does: user errors are one line and exit code 2."""
    try:
        result = app()(args=list(args), standalone_mode=False)
        code = result if isinstance(result, int) else 0
    except RidelabError as exc:
        sys.stderr.write(f"ridelab: error: {exc}\n")
        code = 2
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def palli(tmp_path):
    path = tmp_path / "palli.toml"
    path.write_text(PALLI, encoding="utf-8")
    return str(path)


def test_table_of_estimates_and_fit_quality(capsys, palli):
    code, out, _ = run(
        capsys,
        "identify",
        "palli2022-innova",
        "--data",
        palli,
        "--unknown",
        "body.mass:1 t:5000 kg",
        "--unknown",
        "body.pitch_inertia:1000:5000",
    )
    assert code == 0
    assert "fit: RMS relative residual 0.553 %" in out
    assert "2184.88" in out and "2523.79" in out and "kg·m²" in out
    assert "eigenvalue[1] (bounce)" in out and "2 degrees of freedom" in out


def test_json_contract(capsys, palli):
    code, out, _ = run(
        capsys, "identify", "--data", palli, "--unknown", "body.mass:1000:5000", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert data["vehicle"] == "Toyota Innova (Palli et al. 2022)" and data["success"] is True
    (mass,) = data["unknowns"]
    assert set(mass) == {
        "name",
        "unit",
        "estimate",
        "standard_error",
        "lower",
        "upper",
        "initial",
        "at_bound",
    }
    assert data["n_residuals"] == 4 and data["dof"] == 3


def test_no_fit_prints_the_residuals_and_exits_1(capsys, tmp_path):
    path = tmp_path / "far.csv"
    path.write_text("real,imag\n-1.0,40\n-2.0,60\n", encoding="utf-8")
    code, out, _ = run(capsys, "identify", "--data", str(path), "--unknown", "body.mass:1e3:5e3")
    assert code == 1
    assert "no fit" in out and "Residuals" in out and "eigenvalue[2]" in out
    code, out, _ = run(
        capsys, "identify", "--data", str(path), "--unknown", "body.mass:1e3:5e3", "--json"
    )
    assert code == 1 and json.loads(out)["success"] is False


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--unknown", "body.mass"], "data: missing; give --data FILE"),
        (["--data", "PALLI"], "unknown: missing; give --unknown"),
        (["--data", "PALLI", "--unknown", "body.mas:1:2"], "did you mean 'body.mass'?"),
        (["--data", "PALLI", "--unknown", "body.mass:1:2:3:4"], "expected NAME, NAME:LOW:HIGH"),
        (["--data", "PALLI", "--unknown", "body.mass:2 m:3 m"], "'2 m' has the wrong unit"),
        (["--data", "PALLI", "--unknown", "body.mass:3 t:1 t"], "bounds 3000 kg to 1000 kg"),
        (["--data", "PALLI", "--unknown", "body.mass", "--unknown", "body.mass"], "named twice"),
        (["--data", "nowhere.toml", "--unknown", "body.mass"], "cannot read the data file"),
        (["rao", "--data", "PALLI", "--unknown", "body.mass"], "no such file or preset"),
    ],
)
def test_errors_are_one_line_with_exit_code_2(capsys, palli, args, message):
    args = [palli if a == "PALLI" else a for a in args]
    code, out, err = run(capsys, "identify", *args)
    assert code == 2 and out == ""
    assert err.startswith("ridelab: error: ") and message in err and err.count("\n") == 1


def test_parse_unknown_reads_units_and_initial_values():
    assert parse_unknown("body.pitch_inertia:1000 kg*m^2:5000 kg*m^2:2500 kg*m^2") == (
        "body.pitch_inertia",
        (1000.0, 5000.0, 2500.0),
    )
    assert parse_unknown("rear.damping") == ("rear.damping", None)


def test_data_files_toml_and_csv_agree(tmp_path):
    toml = tmp_path / "d.toml"
    toml.write_text(
        PALLI
        + '[[mode]]\nfrequency = "0.6 Hz"\ndamping_ratio = 0.3\n'
        + '[[mode]]\nfrequency = 1.1\nundamped = true\nfrequency_std = "10 mHz"\n'
        + '[[frf]]\noutput = "body.bounce"\ninput = "front"\nfrequency = "2 Hz"\n'
        + "magnitude = 1.3\nstd = 0.1\n",
        encoding="utf-8",
    )
    data = read_modal_data(toml)
    assert data[0] == Eigenvalue(-1.4145 + 3.516j, label="bounce")
    assert data[2] == Mode(0.6, damping_ratio=0.3)
    assert data[3] == Mode(1.1, undamped=True, frequency_std_hz=0.01)
    assert data[4] == FrfPoint("body.bounce", "front.road", 2.0, magnitude=1.3, std=0.1)
    csv = tmp_path / "d.csv"
    csv.write_text("label,real,imag,std\nbounce,-1.4145,-3.516,\n", encoding="utf-8")
    assert read_modal_data(csv) == (Eigenvalue(-1.4145 + 3.516j, label="bounce"),)
    frf = tmp_path / "f.csv"
    frf.write_text("output,input,frequency,real,imag\nbody.bounce,rear,1.5 Hz,0.5,-1\n")
    assert read_modal_data(frf) == (FrfPoint("body.bounce", "rear.road", 1.5, value=0.5 - 1j),)


@pytest.mark.parametrize(
    ("suffix", "text", "message"),
    [
        (".toml", "[[eigenvalue]]\nreal = -1\nimaj = 3\n", "eigenvalue[1].imaj: unknown key"),
        (".toml", "[[eigenvalue]]\nreal = -1\n", "eigenvalue[1].imag: missing"),
        (".toml", "[[eigenvalu]]\nreal = -1\n", "did you mean 'eigenvalue'?"),
        (".toml", '[[eigenvalue]]\nreal = -1\nimag = "3 Hz"\n', "expected a plain number"),
        (".toml", '[[mode]]\nfrequency = "3 rad/s"\n', "mode[1].frequency: '3 rad/s' has the"),
        (".toml", "[[mode]]\nfrequency = nan\n", "mode[1].frequency: nan Hz must be finite"),
        (".toml", "", "data: empty"),
        (".toml", "[[mode]\n", "malformed TOML"),
        (".csv", "a,b\n1,2\n", "columns: a, b: expected real,imag"),
        (".txt", "", "expected a .toml or .csv file"),
    ],
)
def test_bad_data_files(tmp_path, suffix, text, message):
    path = tmp_path / f"data{suffix}"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError) as info:
        read_modal_data(path)
    assert str(info.value).startswith(str(path)) and message in str(info.value)
    assert "\n" not in str(info.value)


def test_missing_data_file(tmp_path):
    with pytest.raises(ParameterError, match="cannot read the data file"):
        read_modal_data(tmp_path / "nowhere.toml")
