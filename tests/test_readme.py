"""The README's Python examples run, and its printed answers hold."""

from __future__ import annotations

import re
from pathlib import Path

from tests.conftest import check_python_blocks

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_opens_with_the_two_commands():
    head = "\n".join(README.read_text(encoding="utf-8").splitlines()[:20])
    assert "make run" in head and "make test" in head


def test_readme_python_examples_run_and_print_what_they_say():
    check_python_blocks(README, minimum=2)


def test_readme_json_example_matches_the_tool(capsys):
    import json

    from ridelab.cli import main

    text = README.read_text(encoding="utf-8")
    example = json.loads(re.findall(r"```json\n(.*?)```", text, flags=re.S)[0])
    main(["modes", "--json"])
    real = json.loads(capsys.readouterr().out)
    assert example["vehicle"] == real["vehicle"] and example["model"] == real["model"]
    shown, actual = example["modes"][0], real["modes"][0]
    assert shown["eigenvalue"] == [round(v, 3) for v in actual["eigenvalue"]]
    assert shown["shape"]["body.pitch"][1] == round(actual["shape"]["body.pitch"][1], 1)
    assert example["undamped_modes"][0]["node_m"] == round(real["undamped_modes"][0]["node_m"], 3)
