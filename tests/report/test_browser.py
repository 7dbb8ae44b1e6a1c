"""The report in a real headless browser: no console errors, every figure loads.

Chromium (Debian's ``chromium`` package, which ``make test`` installs) loads the page
from disk with logging on. Chromium logs every console message and uncaught exception
of the page on stderr as ``...:CONSOLE:...`` lines, whatever their level (``error``,
``warn``, ``log``); the report writes none, so any such line fails the test. That this
catches a ``console.error`` and an uncaught exception is itself tested, on a copy of the
report with both injected, and that a figure that does not decode is caught, on a copy
with a broken image.
"""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

CHROMIUM = next(
    (path for name in ("chromium", "chromium-browser") if (path := shutil.which(name))), None
)
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium not found (make test installs Debian's chromium)"
)
FLAGS = ["--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"]


def browse(path, *extra):
    """Load a page; return (the DOM after load, the console lines chromium logged)."""
    run = subprocess.run(
        [CHROMIUM, *FLAGS, "--enable-logging=stderr", "--v=0", *extra, path.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    console = [line for line in run.stderr.splitlines() if ":CONSOLE" in line]
    return run.stdout, console


def body_attributes(dom):
    body = re.search(r"<body([^>]*)>", dom)
    assert body, "no <body> in the dumped DOM"
    return dict(re.findall(r'([\w-]+)="([^"]*)"', body.group(1)))


def test_the_report_loads_without_console_errors_and_every_figure_decodes(written):
    dom, console = browse(written.html, "--dump-dom")
    assert console == []
    attributes = body_attributes(dom)
    assert attributes["data-figures-loaded"] == "true"
    assert int(attributes["data-figures"]) == len(written.figures) // 2  # PNG + SVG each


def test_a_screenshot_is_saved(written, tmp_path):
    shot = tmp_path / "report.png"
    _, console = browse(written.html, f"--screenshot={shot}", "--window-size=1280,4000")
    assert console == []
    data = shot.read_bytes()
    assert data.startswith(b"\x89PNG")
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (1280, 4000)


def test_the_checks_catch_console_errors_and_broken_figures(written, tmp_path):
    html = written.html.read_text(encoding="utf-8")
    injected = tmp_path / "injected.html"
    injected.write_text(
        html.replace(
            "</body>",
            '<script>console.error("injected failure"); undefinedFunction();</script></body>',
        ),
        encoding="utf-8",
    )
    _, console = browse(injected, "--dump-dom")
    assert any("injected failure" in line for line in console)
    assert any("undefinedFunction" in line for line in console)

    broken = tmp_path / "broken.html"
    broken.write_text(
        html.replace('src="data:image/png;base64,', 'src="data:image/png;base64,AAAA', 1),
        encoding="utf-8",
    )
    dom, _ = browse(broken, "--dump-dom")
    assert body_attributes(dom)["data-figures-loaded"] == "false"
