"""The shape of src/: short functions, and the import graph in plain sight.

No function over about 80 lines outside the numba kernels (a kernel keeps its loop whole,
and says so); an import of ridelab's own modules inside a function only in the command
line (it imports the library inside a command, for start-up time, as the layer contract in
pyproject.toml says) and where one is named below with its reason.
"""

from __future__ import annotations

import ast
from pathlib import Path

SOURCE = Path(__file__).resolve().parents[1] / "src" / "ridelab"
LIMIT = 80
KERNELS = {"njit", "jit", "vectorize", "guvectorize"}
#: Function-level imports of ridelab's own modules outside the command line, and why.
INNER_IMPORTS = {
    # `import ridelab` stays quick: identification pulls in scipy.optimize and design
    ("__init__.py", "__getattr__"),
    # building the model-file parser's pydantic models costs every `import ridelab` ~8 ms
    ("models/_files.py", "_parse_file"),
}


def long_functions(tree: ast.AST) -> list[tuple[str, int]]:
    """Functions over LIMIT lines that are not numba kernels: (name, lines)."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            decorators = {ast.unparse(d).split("(")[0].split(".")[-1] for d in node.decorator_list}
            lines = node.end_lineno - node.lineno + 1
            if lines > LIMIT and not decorators & KERNELS:
                found.append((node.name, lines))
    return found


def inner_imports(tree: ast.AST) -> list[str]:
    """Functions that import ridelab's own modules inside their bodies."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            for sub in ast.walk(node):
                if isinstance(sub, ast.ImportFrom) and (
                    sub.level > 0 or (sub.module or "").startswith("ridelab")
                ):
                    found.append(node.name)
                    break
    return found


def sources() -> dict[str, ast.AST]:
    return {
        str(path.relative_to(SOURCE)): ast.parse(path.read_text(encoding="utf-8"))
        for path in sorted(SOURCE.rglob("*.py"))
    }


def test_no_function_is_over_80_lines_outside_the_kernels():
    offenders = [
        f"{name}:{function} ({lines} lines)"
        for name, tree in sources().items()
        for function, lines in long_functions(tree)
    ]
    assert not offenders, offenders


def test_inner_imports_of_ridelab_are_in_the_cli_or_named_with_a_reason():
    offenders = [
        f"{name}:{function}"
        for name, tree in sources().items()
        if not name.startswith("cli/")
        for function in inner_imports(tree)
        if (name, function) not in INNER_IMPORTS
    ]
    assert not offenders, offenders


def test_the_checks_can_fail():
    body = "\n".join(f"    x{i} = {i}" for i in range(LIMIT))
    tree = ast.parse(f"def long():\n{body}\n\n@numba.njit\ndef kernel():\n{body}\n")
    assert long_functions(tree) == [("long", LIMIT + 1)]
    assert inner_imports(ast.parse("def f():\n    from .x import y\n")) == ["f"]
    assert inner_imports(ast.parse("def f():\n    import numpy\n")) == []
