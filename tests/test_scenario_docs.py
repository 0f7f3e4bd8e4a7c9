"""docs/scenario.md is generated from the schema and must equal the generator's output."""

from __future__ import annotations

from pathlib import Path

from shiftmass.simulation.scenario.docs import main, render
from shiftmass.simulation.scenario.schema import SCHEMA

DOC = Path(__file__).resolve().parents[1] / "docs" / "scenario.md"


def test_committed_reference_equals_the_generated_text():
    assert DOC.read_text(encoding="utf-8") == render(), (
        "docs/scenario.md is stale: run `python -m shiftmass.simulation.scenario.docs > docs/scenario.md`")


def test_every_section_and_key_is_documented():
    text = render()
    for section in SCHEMA:
        assert f"[{section.name}]" in text
        for key in section.keys:
            assert f"| `{key.name}` |" in text, f"{section.name}.{key.name}"
            assert key.description


def test_entry_point_prints_the_reference(capsys):
    main()
    assert capsys.readouterr().out == render()
