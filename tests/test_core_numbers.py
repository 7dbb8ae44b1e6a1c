"""Every number unchanged: ``scripts/core_numbers.py`` against the table kept from 29c68e2.

Select alone with ``pytest -k core_numbers``. A failure lists the missing and extra keys and,
per group, the worst offenders; ``python scripts/core_numbers.py --check
tests/data/core_numbers.csv.gz`` prints the same.
"""

from __future__ import annotations

import dataclasses
import gzip
import importlib.util
import math
import sys
from pathlib import Path

import pytest

import ridelab

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "core_numbers.py"


def _load_script():
    spec = importlib.util.spec_from_file_location("core_numbers", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # the dataclasses look their module up
    spec.loader.exec_module(module)
    return module


core_numbers = _load_script()


@pytest.fixture(scope="module")
def kept():
    return core_numbers.read(core_numbers.TABLE)


def test_core_numbers_are_unchanged(kept):
    problems = core_numbers.compare(kept, core_numbers.collect())
    assert not problems, "numbers changed:\n" + "\n".join(problems)


def test_core_numbers_table_names_its_commit_and_covers_every_model(kept):
    first = gzip.decompress(core_numbers.TABLE.read_bytes()).decode().splitlines()[0]
    assert first.startswith("#") and core_numbers.MADE_AT in first
    groups = {row.group for row in kept}
    for name in [*ridelab.list_presets(), "half-car", "cab-on-frame-truck"]:
        assert f"modes/{name}/eigenvalues" in groups
    assert any(g.startswith("iterative/identify/") for g in groups)
    assert any(g.startswith("iterative/optimize/sweep-half-car/") for g in groups)


def _largest(rows, group):
    return max(abs(r.value) for r in rows if r.group == group and math.isfinite(r.value))


def _replaced(rows, key, value):
    return [dataclasses.replace(r, value=value) if r.key == key else r for r in rows]


def _row(rows, prefix):
    return next(r for r in rows if r.group.startswith(prefix) and r.value != 0.0)


def test_core_numbers_comparison_reports_a_value_just_beyond_its_tolerance(kept):
    row = _row(kept, "frf/ctms-bus/body.bounce/")
    scale = _largest(kept, row.group)
    assert core_numbers.compare(kept, _replaced(kept, row.key, row.value + 0.5e-12 * scale)) == []
    problems = core_numbers.compare(kept, _replaced(kept, row.key, row.value + 2e-12 * scale))
    assert len(problems) == 1
    assert problems[0].startswith(f"{row.group}: 1 out of tolerance") and row.key in problems[0]


def test_core_numbers_comparison_holds_iterative_rows_to_their_own_tolerance(kept):
    row = _row(kept, "iterative/identify/")
    assert row.rtol is not None and row.rtol > 1e-12
    scale = _largest(kept, row.group)
    inside = _replaced(kept, row.key, row.value + 0.5 * row.rtol * scale)
    assert core_numbers.compare(kept, inside) == []
    outside = _replaced(kept, row.key, row.value + 2 * row.rtol * scale)
    assert row.key in core_numbers.compare(kept, outside)[0]


def test_core_numbers_comparison_reports_missing_extra_and_nan(kept):
    row = _row(kept, "modes/rao-car/")
    missing = [r for r in kept if r.key != row.key]
    assert core_numbers.compare(kept, missing) == [f"1 keys missing: {row.key}"]
    extra = [*kept, core_numbers.Row("new", "new/x", 1.0)]
    assert core_numbers.compare(kept, extra) == ["1 keys extra: new/x"]
    assert row.key in core_numbers.compare(kept, _replaced(kept, row.key, math.nan))[0]
    node = next(r for r in kept if math.isnan(r.value))  # a mode without a node
    assert core_numbers.compare(kept, _replaced(kept, node.key, 0.0))[0].startswith(node.group)
