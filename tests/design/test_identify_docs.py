"""docs/identify.md: its Python examples print what they say, its files and command work."""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import textwrap
import tomllib
from pathlib import Path

from ridelab.design._measured import parse_modal_data

DOC = Path(__file__).resolve().parents[2] / "docs" / "identify.md"


def blocks(language: str) -> list[str]:
    text = DOC.read_text(encoding="utf-8")
    found = re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)
    return [textwrap.dedent(block) for block in found]


def test_python_examples_run_and_print_what_they_say():
    namespace: dict = {}
    python = blocks("python")
    assert len(python) >= 3
    for block in python:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(block, str(DOC), "exec"), namespace)
        promised = [line.split("# ", 1)[1] for line in block.splitlines() if line.startswith("# ")]
        assert promised
        printed = out.getvalue().splitlines()
        for line in promised:
            assert line in printed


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
