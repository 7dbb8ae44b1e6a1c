"""Shared fixtures: one short reproduction of Palli et al. (2022), written once."""

from __future__ import annotations

import json

import pytest

from ridelab.report import reproduce, write_report


@pytest.fixture(scope="session")
def reproduction():
    # short runs keep the suite fast; the full-length ones are `make run`'s
    return reproduce(
        "palli2022", free_duration=8.0, road_duration=3.0, points=40, ride_speeds=[20.0, 30.0]
    )


@pytest.fixture(scope="session")
def written(reproduction, tmp_path_factory):
    folder = tmp_path_factory.mktemp("report") / "palli2022"
    files = write_report(reproduction.report, folder, reproduction=reproduction)
    return files


@pytest.fixture(scope="session")
def document(written):
    return json.loads(written.json.read_text(encoding="utf-8"))


@pytest.fixture
def tiny_figures(monkeypatch):
    """Replace the report's figures by blank ones: for tests of writing, not of drawing."""
    from matplotlib.figure import Figure

    import ridelab.report._figures as figures
    import ridelab.report._render as render

    def tiny(data):
        return {name: Figure(figsize=(1, 1)) for name in figures.figure_names(data)}

    # where the page is written, which imports the function by name
    monkeypatch.setattr(render, "report_figures", tiny)
