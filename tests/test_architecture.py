"""Layering rule of docs/architecture.md: imports point one way only."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "shiftmass"
ORDER = ["kernels", "models", "simulation", "analyses", "reports", "cli"]


def imported_layers(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return {name.split(".")[1] for name in names if name.startswith("shiftmass.") and name.count(".") >= 1}


@pytest.mark.parametrize("layer", ORDER)
def test_layer_imports_only_lower_layers(layer):
    forbidden = set(ORDER[ORDER.index(layer) + 1:])
    # the public façades (shiftmass.environment, shiftmass.aero) are for users and upper layers only
    if layer in ("kernels", "models"):
        forbidden |= {"environment", "aero"}
    offenders = {}
    for path in (PACKAGE / layer).rglob("*.py"):
        bad = imported_layers(path) & forbidden
        if bad:
            offenders[str(path.relative_to(PACKAGE))] = sorted(bad)
    assert not offenders, offenders
