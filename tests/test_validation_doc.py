"""docs/validation.md must not go stale: every ``tests/<file>.py::<test_name>`` it cites exists.

Test names are collected by parsing the test files with ``ast`` (module-level ``test_*`` functions and
``test_*`` methods of ``Test*`` classes), so nothing is imported or run.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "validation.md"
REFERENCE = re.compile(r"tests/([\w/]+\.py)::(\w+)")


def collected_test_names(path: Path) -> set[str]:
    """Names of the test functions pytest collects from ``path`` (functions and ``Test*`` class methods)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name.startswith("test"):
            names.add(node.name)
        elif isinstance(node, ast.ClassDef) and node.name.startswith("Test"):
            names.update(item.name for item in node.body
                         if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)) and item.name.startswith("test"))
    return names


def references(text: str) -> list[tuple[str, str]]:
    return REFERENCE.findall(text)


def test_reference_pattern_and_collector():
    text = "see `tests/test_a.py::test_one` and `tests/sub/test_b.py::test_two[x]`, not tests/x.py alone"
    assert references(text) == [("test_a.py", "test_one"), ("sub/test_b.py", "test_two")]
    names = collected_test_names(Path(__file__))
    assert names == {"test_reference_pattern_and_collector", "test_every_referenced_test_exists"}


def test_every_referenced_test_exists():
    text = DOC.read_text(encoding="utf-8")
    cited = references(text)
    assert len(cited) >= 100, f"docs/validation.md cites only {len(cited)} tests; the pattern may be broken"
    cache: dict[str, set[str]] = {}
    missing = []
    for file, name in cited:
        path = REPO / "tests" / file
        if file not in cache:
            cache[file] = collected_test_names(path) if path.is_file() else set()
        if name not in cache[file]:
            missing.append(f"tests/{file}::{name}" + ("" if path.is_file() else " (no such file)"))
    assert not missing, "docs/validation.md cites tests that do not exist:\n" + "\n".join(sorted(set(missing)))
