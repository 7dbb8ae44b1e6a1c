"""docs/models.md: its Python examples print what they say; its TOML example is the shipped file."""

from __future__ import annotations

import tomllib
from pathlib import Path

from tests.conftest import check_python_blocks, markdown_blocks

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "docs" / "models.md"


def test_models_doc_python_examples_run_and_print_what_they_say():
    check_python_blocks(MODELS, minimum=3)


def test_models_doc_toml_example_is_the_shipped_quarter_car():
    (shown,) = markdown_blocks(MODELS, "toml")
    shipped = tomllib.loads((ROOT / "examples" / "quarter-car-by-hand.toml").read_text("utf-8"))
    shown = tomllib.loads(shown)
    assert shown["bodies"] == shipped["bodies"]
    assert shown["connections"] == shipped["connections"]
