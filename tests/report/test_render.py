"""The written report: its files, self-containment, and atomic writing."""

from __future__ import annotations

import json
import re

import pytest

from ridelab import ParameterError
from ridelab.report import report_data, write_report

SHORT = {"free_duration": 3.0, "road_duration": 1.0, "points": 12, "ride_speeds": [20.0]}


def test_the_report_folder_holds_every_file(written, reproduction):
    folder = written.folder
    assert written.html.is_file() and written.json.is_file()
    assert (folder / "reproduction.csv").is_file()
    stems = {p.stem for p in written.figures}
    assert {
        "mode_shapes",
        "psd_1",
        "psd_2",
        "road_response",
        "bode_body_bounce",
        "bode_body_pitch",
        "ride",
        "coupling_bound",
    } <= stems
    for stem in stems:
        assert (folder / "figures" / f"{stem}.png").read_bytes().startswith(b"\x89PNG")
        assert b"<svg" in (folder / "figures" / f"{stem}.svg").read_bytes()[:400]
    rows = (folder / "reproduction.csv").read_text(encoding="utf-8").splitlines()
    assert len(rows) == len(reproduction.rows) + 1
    assert not [p for p in folder.parent.iterdir() if p.name.startswith(".")]  # no temp left


def test_the_page_is_self_contained(written):
    html = written.html.read_text(encoding="utf-8")
    # no external script, style sheet, font or image: everything is inline or data:
    assert not re.search(r"""(src|href)\s*=\s*["'](?!data:|#)""", html)
    assert "<link" not in html and "@import" not in html and "url(" not in html
    images = re.findall(r"<img [^>]*>", html)
    assert len(images) == len({p.stem for p in written.figures})
    assert all('src="data:image/png;base64,' in img for img in images)
    assert "figuresLoaded" in html


def test_every_row_and_published_value_is_on_the_page(written, reproduction):
    html = written.html.read_text(encoding="utf-8")
    for row in reproduction.rows:
        assert f'id="row-{row.id}"' in html
    assert "Published vs ridelab" in html


def test_json_is_strict_and_holds_the_reproduction(written, reproduction):
    text = written.json.read_text(encoding="utf-8")
    assert "NaN" not in text and "Infinity" not in text
    document = json.loads(text)
    assert len(document["reproduction"]["rows"]) == len(reproduction.rows)
    assert document["reproduction"]["counts"]["differs"] == reproduction.count("differs")
    assert document["published"]["source"].startswith("Palli")


def test_text_is_escaped(tiny_figures, tmp_path):
    path = tmp_path / "car.toml"
    path.write_text(
        open("src/ridelab/presets/ctms-bus.toml", encoding="utf-8")
        .read()
        .replace(
            'name = "Quarter bus (CTMS suspension example)"', 'name = "<script>alert(1)</script>"'
        ),
        encoding="utf-8",
    )
    files = write_report(report_data(str(path), **SHORT), tmp_path / "out")
    html = files.html.read_text(encoding="utf-8")
    assert "<script>alert(1)" not in html and "&lt;script&gt;alert(1)" in html


def test_a_failure_leaves_nothing_behind(tiny_figures, tmp_path, monkeypatch):
    data = report_data("ctms-bus", **SHORT)
    import ridelab.report._render as render

    def broken(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(render, "render_html", broken)
    with pytest.raises(RuntimeError):
        write_report(data, tmp_path / "out")
    assert list(tmp_path.iterdir()) == []


def test_an_earlier_report_is_replaced_only_by_a_complete_one(tiny_figures, tmp_path, monkeypatch):
    data = report_data("ctms-bus", **SHORT)
    first = write_report(data, tmp_path / "out")
    before = first.json.read_text(encoding="utf-8")
    import ridelab.report._render as render

    real = render.render_html
    monkeypatch.setattr(render, "render_html", lambda *a, **k: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        write_report(data, tmp_path / "out")
    assert first.json.read_text(encoding="utf-8") == before  # the old one is intact
    monkeypatch.setattr(render, "render_html", real)
    write_report(data, tmp_path / "out")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_bad_targets_are_refused_before_any_work(tiny_figures, tmp_path):
    data = report_data("ctms-bus", **SHORT)
    afile = tmp_path / "a.txt"
    afile.write_text("x")
    with pytest.raises(ParameterError, match="is a file"):
        write_report(data, afile)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    with pytest.raises(ParameterError, match="holds no ridelab report"):
        write_report(data, mine)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    with pytest.raises(ParameterError, match="does not exist"):
        write_report(data, tmp_path / "missing" / "out")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "mine"]
