"""Reports: one self-contained HTML page per vehicle, and paper reproductions.

Compute, draw and render apart: :func:`report_data` runs the analyses and returns
a frozen :class:`ReportData` (``to_dict()`` is ``report.json``); the figures are
built from it (:func:`report_figures`, matplotlib without a display); and
:func:`write_report` renders the Jinja2 page with the figures embedded and writes the
folder atomically. :func:`reproduce` checks a paper's printed numbers against ridelab's,
each difference with a computed reason.

Examples
--------
>>> from ridelab.report import report_data
>>> data = report_data("rao-car", free_duration=4.0, road_duration=2.0, points=20,
...                    ride_speeds=[20.0])
>>> [(row.quantity, row.status) for row in data.published][:2]
[('undamped.bounce.frequency', 'agrees'), ('undamped.pitch.frequency', 'agrees')]
"""

from ..models._files import Published, PublishedValue, published_values
from ._checks import (
    FrequencyPairCheck,
    InverseSumCheck,
    check_frequency_pair,
    check_inverse_eigenvalue_sum,
    coupling_coefficient,
    mass_inertia_for_frequencies,
    mode_ratio_inertia_ratio,
)
from ._data import (
    DEFAULT_ROAD,
    DEFAULT_SPEED,
    REPORT_STEPS,
    RIDE_CLASSES,
    RIDE_SPEEDS,
    ReportData,
    report_data,
)
from ._figures import report_figures
from ._palli2022 import REPRODUCE_STEPS, Reproduction, ReproductionRow, reproduce_palli2022
from ._render import RENDER_STEPS, ReportFiles, render_html, write_report
from ._reproduce import REPRODUCTIONS, reproduce

__all__ = [
    "DEFAULT_ROAD",
    "DEFAULT_SPEED",
    "RENDER_STEPS",
    "REPORT_STEPS",
    "REPRODUCE_STEPS",
    "REPRODUCTIONS",
    "RIDE_CLASSES",
    "RIDE_SPEEDS",
    "FrequencyPairCheck",
    "InverseSumCheck",
    "Published",
    "PublishedValue",
    "ReportData",
    "ReportFiles",
    "Reproduction",
    "ReproductionRow",
    "check_frequency_pair",
    "check_inverse_eigenvalue_sum",
    "coupling_coefficient",
    "mass_inertia_for_frequencies",
    "mode_ratio_inertia_ratio",
    "published_values",
    "render_html",
    "report_data",
    "report_figures",
    "reproduce",
    "reproduce_palli2022",
    "write_report",
]
