"""Fuzzing of scenario files with Hypothesis: whatever the file holds — random TOML values at random key paths,
random documents, random bytes — ``shiftmass check`` never raises; it exits 0, or 2 with one message."""

from __future__ import annotations

import datetime as dt
import math
import re
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from campaign_support import QUICK_SCENARIO
from shiftmass.cli.main import main
from shiftmass.simulation.scenario import ScenarioError, parse_scenario

TEXT = QUICK_SCENARIO.read_text(encoding="utf-8")
LINES = TEXT.splitlines()
ASSIGNMENTS = [i for i, line in enumerate(LINES) if re.match(r"^[A-Za-z_]+\s*=", line)]
DOCUMENT = tomllib.loads(TEXT)
FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

toml_literals = st.one_of(
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(lambda x: "nan" if math.isnan(x) else
                                                       ("inf" if x > 0 else "-inf") if math.isinf(x) else repr(x)),
    st.sampled_from(["true", "false", "[]", "{}", "[1, 2, 3]", "[[1], [2]]", '{ distribution = "normal" }',
                     '{ distribution = "uniform", low = 1, high = 0 }', "1979-05-27T07:32:00Z", "1979-05-27",
                     "07:32:00", '"../../evil"', '"/abs/path"', '""', '"\\u00e9t\\u00e9"', "1e999", "-0.0",
                     "0x7fffffffffffffff", "99999999999999999999", '"mean"', '"sentman"', '"zarr"']),
    st.text(max_size=20).map(lambda s: '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'),
    st.text(max_size=12),  # raw text: often not TOML at all
)


def check(tmp_path: Path, content: bytes, capsys) -> None:
    path = tmp_path / "fuzz.toml"
    path.write_bytes(content)
    try:
        code = main(["check", str(path), "--out", str(tmp_path / "out")])
    except SystemExit as stop:  # argparse only; never for a file's content
        pytest.fail(f"SystemExit {stop.code}")
    captured = capsys.readouterr()
    assert code in (0, 2)
    if code == 2:
        assert captured.err.startswith("shiftmass check: error: ") and captured.err.count("error:") == 1
        assert "Traceback" not in captured.err
    else:
        assert captured.out.startswith("scenario ")


@FUZZ
@given(lines=st.lists(st.tuples(st.sampled_from(ASSIGNMENTS), toml_literals), min_size=1, max_size=3))
def test_random_values_at_random_keys(tmp_path_factory, capsys, lines):
    edited = list(LINES)
    for index, literal in lines:
        key = edited[index].split("=", 1)[0]
        edited[index] = f"{key}= {literal}"
    check(tmp_path_factory.mktemp("fuzz"), "\n".join(edited).encode("utf-8", "surrogatepass"), capsys)


@FUZZ
@given(section=st.sampled_from(sorted(DOCUMENT)), key=st.text(min_size=1, max_size=8), literal=toml_literals)
def test_random_new_keys(tmp_path_factory, capsys, section, key, literal):
    quoted = '"' + key.replace("\\", "\\\\").replace('"', '\\"') + '"'
    text = TEXT.replace(f"[{section}]\n", f"[{section}]\n{quoted} = {literal}\n", 1)
    check(tmp_path_factory.mktemp("fuzz"), text.encode("utf-8", "surrogatepass"), capsys)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=300) | st.binary(max_size=200).map(lambda b: TEXT.encode()[:400] + b))
def test_random_bytes(tmp_path_factory, capsys, data):
    check(tmp_path_factory.mktemp("fuzz"), data, capsys)


scalars = st.one_of(st.none(), st.booleans(), st.integers(min_value=-(2**80), max_value=2**80),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=10),
                    st.datetimes(min_value=dt.datetime(1, 1, 1), max_value=dt.datetime(9999, 12, 31)))
values = st.recursive(scalars, lambda children: st.lists(children, max_size=4)
                      | st.dictionaries(st.text(max_size=8), children, max_size=4), max_leaves=8)


@settings(max_examples=30, deadline=None)
@given(path=st.lists(st.sampled_from(sorted({k for section in DOCUMENT.values() if isinstance(section, dict)
                                              for k in section} | set(DOCUMENT))), min_size=1, max_size=2),
       value=values)
def test_random_structures_in_the_parsed_document(path, value):
    """The validator on parsed documents with any value (also ones TOML cannot write: None, NaN keys)."""
    import copy

    document = copy.deepcopy(DOCUMENT)
    target = document
    for name in path[:-1]:
        target = target.setdefault(name, {}) if isinstance(target, dict) else {}
        if not isinstance(target, dict):
            target = {}
    target[path[-1]] = value
    try:
        parse_scenario(document, source="fuzz")
    except ScenarioError as error:
        assert str(error).startswith("fuzz: ")
