"""docs/sweeps.md: its Python examples print what they say, its spec is the example's."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from tests.conftest import check_python_blocks, markdown_blocks, run_cli

from ridelab.design._spec import design_table, load_spec, parse_spec

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "sweeps.md"


def test_python_examples_run_and_print_what_they_say(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the examples write results.parquet here
    check_python_blocks(DOC, minimum=4)


def test_the_documented_spec_is_the_example_file():
    (block,) = markdown_blocks(DOC, "toml")
    documented = parse_spec(block, folder=ROOT / "examples")
    example = load_spec(ROOT / "examples" / "sweep-half-car.toml")
    assert documented.names == example.names
    assert documented.constraints == example.constraints
    assert documented.objectives == example.objectives
    assert np.array_equal(design_table(documented), design_table(example))


def test_the_documented_error_line(tmp_path, capsys, monkeypatch):
    (block,) = markdown_blocks(DOC, "toml")
    monkeypatch.chdir(tmp_path)
    text = block.replace('"half-car.toml"', f'"{ROOT / "examples" / "half-car.toml"}"')
    Path("spec.toml").write_text(text.replace('"front.damping" =', '"front.dampng" ='))
    code, _, err = run_cli(capsys, "sweep", "spec.toml", "--out", "results.parquet")
    documented = re.search(
        r"^ridelab: error: spec\.toml: parameters\.front\.dampng.*$", DOC.read_text(), re.M
    )
    assert code == 2 and err.strip() == documented.group(0)
    assert not Path("results.parquet").exists()
