"""docs/identify.md: its Python examples print what they say, its files and command work."""

from __future__ import annotations

import shlex
import tomllib
from pathlib import Path

from tests.conftest import check_python_blocks, markdown_blocks

from ridelab.design import parse_modal_data

DOC = Path(__file__).resolve().parents[2] / "docs" / "identify.md"


def blocks(language: str) -> list[str]:
    return markdown_blocks(DOC, language)


def test_python_examples_run_and_print_what_they_say():
    check_python_blocks(DOC, minimum=3)


def test_toml_examples_are_valid_data_files():
    toml = blocks("toml")
    assert len(toml) >= 2
    kinds = set()
    for block in toml:
        data = parse_modal_data(tomllib.loads(block))
        kinds |= {type(d).__name__ for d in data}
    assert kinds == {"Eigenvalue", "Mode", "FrfPoint"}


def test_the_command_runs_on_the_documented_file(tmp_path, monkeypatch, capsys):
    from tests.design.test_identify_cli import run

    (tmp_path / "palli.toml").write_text(blocks("toml")[0], encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    (command,) = [line for line in blocks("console")[0].splitlines() if line.startswith("$ ")]
    args = shlex.split(command[2:])
    assert args[:2] == ["ridelab", "identify"]
    code, out, _ = run(capsys, *args[1:])
    assert code == 0 and "2184.88" in out and "fit: RMS relative residual 0.553 %" in out
