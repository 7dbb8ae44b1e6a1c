"""read_acceleration_record and comfort_summary: what ridelab comfort does, from Python."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from tests.conftest import run_cli

from ridelab import (
    AccelerationRecord,
    ComfortSummary,
    ParameterError,
    comfort_summary,
    read_acceleration_record,
)
from ridelab.standards import iso_2631_1

FS = 1000.0


@pytest.fixture
def record_file(tmp_path):
    t = np.arange(0.0, 20.0, 1 / FS)
    az = 0.8 * np.sin(2 * np.pi * 4.0 * t) + 0.2 * np.sin(2 * np.pi * 11.0 * t + 0.3)
    path = tmp_path / "record.csv"
    pd.DataFrame({"time": t, "az": az, "ax": 0.5 * az}).to_csv(path, index=False)
    return path


@pytest.mark.parametrize("weighting", ["Wk", "Wd", "Wf"])
def test_the_summary_is_the_standard_applied_by_hand(capsys, record_file, weighting):
    summary = comfort_summary(read_acceleration_record(record_file, "az"), weighting)
    frame = pd.read_csv(record_file)
    fs = 1.0 / np.diff(frame["time"].to_numpy()).mean()
    aw = iso_2631_1.weighted_acceleration(frame["az"].to_numpy(), fs, weighting)
    assert summary == ComfortSummary(
        weighting=weighting,
        weighted_rms=iso_2631_1.weighted_rms(frame["az"].to_numpy(), fs, weighting),
        vdv=iso_2631_1.vdv(aw, fs),
        mtvv=iso_2631_1.mtvv(aw, fs),
        crest_factor=iso_2631_1.crest_factor(aw),
    )
    code, stdout, _ = run_cli(
        capsys, "comfort", str(record_file), "--column", "az", "--weighting", weighting, "--json"
    )
    assert code == 0 and json.loads(stdout) == summary.to_dict()


def test_a_sine_record_against_the_closed_form():
    t = np.arange(0.0, 40.0, 1 / FS)
    f0, amplitude = 6.0, 1.5
    summary = comfort_summary(AccelerationRecord(t, amplitude * np.sin(2 * np.pi * f0 * t)))
    weighted = amplitude * iso_2631_1.weighting_magnitude("Wk", f0)
    assert summary.weighted_rms == pytest.approx(weighted / np.sqrt(2), rel=0.01)
    # VDV of a steady sine of amplitude a over T: a (3 T / 8)^(1/4)
    assert summary.vdv == pytest.approx(weighted * (3 * 40.0 / 8) ** 0.25, rel=0.01)
    assert summary.comfort == iso_2631_1.comfort_reaction(summary.weighted_rms)
    assert summary.to_dataframe().loc[0, "comfort"] == summary.comfort


def test_the_record_reads_the_named_columns(record_file):
    record = read_acceleration_record(record_file, "ax")
    assert record.label == "ax" and record.fs == pytest.approx(FS, rel=1e-9)
    np.testing.assert_array_equal(record.acceleration, pd.read_csv(record_file)["ax"].to_numpy())
    assert list(record.to_dataframe().columns) == ["time", "ax"]


def _one_line(error: pytest.ExceptionInfo) -> str:
    text = str(error.value)
    assert "\n" not in text
    return text


def test_an_unknown_column_names_those_found(record_file):
    with pytest.raises(ParameterError) as error:
        read_acceleration_record(record_file, "az2")
    assert _one_line(error).startswith("az2: no such column") and "found time, az, ax" in str(
        error.value
    )


def test_a_non_uniform_time_column_is_refused():
    t = np.arange(0.0, 5.0, 1e-3)
    t[10] += 3e-4
    with pytest.raises(ParameterError) as error:
        AccelerationRecord(t, np.zeros_like(t), label="az", time_label="t")
    assert _one_line(error) == "t: samples must be uniformly spaced in time"


def test_a_bad_weighting_name_is_refused(record_file):
    record = read_acceleration_record(record_file, "az")
    with pytest.raises(ParameterError) as error:
        comfort_summary(record, "Wz")
    assert _one_line(error).startswith("weighting: 'Wz' is not an ISO 2631-1 weighting")


@pytest.mark.parametrize(
    ("time", "values", "fragment"),
    [
        ([0.0, 0.001, 0.002], [0.0, np.nan, 0.0], "az: sample 2 is not a number"),
        ([0.0, 0.002, 0.001], [0.0, 0.0, 0.0], "time: times must increase"),
        ([0.0, 0.001], [0.0], "az: 1 samples for 2 times"),
    ],
)
def test_bad_samples_are_one_line(time, values, fragment):
    with pytest.raises(ParameterError) as error:
        AccelerationRecord(np.array(time), np.array(values), label="az")
    assert _one_line(error) == fragment


def test_a_record_too_short_for_the_running_rms():
    t = np.arange(0.0, 0.5, 1e-3)
    with pytest.raises(ParameterError) as error:
        comfort_summary(AccelerationRecord(t, np.sin(t)))
    assert "shorter than the 1 s running RMS" in _one_line(error)
