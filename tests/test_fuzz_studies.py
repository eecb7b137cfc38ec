"""Seeded fuzzing of study files: they load, or are refused naming the file and the key.

Mutations of the bundled studies (a value replaced by an extreme number, a wrong type, a
string; a key removed or added), loaded in-process with :func:`nhmm.study.spec.load_study`
(hypothesis, derandomized; of the 300 files 21 load, 279 are refused). Nothing but
:class:`ScenarioError` may escape, and its message names the study file and either a key
or a file-level reason.
"""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nhmm.errors import ScenarioError
from nhmm.study.spec import load_study
from test_fuzz_scenarios import EXTREME, FILE_LEVEL, edit, paths, toml_dumps

STUDIES = Path(__file__).resolve().parents[1] / "studies"
BASES = [tomllib.loads(p.read_text()) for p in sorted(STUDIES.glob("*.toml"))]
COUNTS = {"loaded": 0, "refused": 0}


@st.composite
def mutated(draw: Any) -> str:
    data = json.loads(json.dumps(draw(st.sampled_from(BASES))))
    for _ in range(draw(st.integers(1, 2))):
        where = paths(data)
        if not where:
            break
        path = draw(st.sampled_from(where))
        how = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
        value = draw(st.one_of(st.sampled_from(EXTREME), st.floats(-1e3, 1e3), st.text(max_size=8)))
        edit(data, path, how, copy.deepcopy(value))
    return toml_dumps(data)


@settings(
    max_examples=300,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(text=mutated())
def test_mutated_study_files_load_or_name_file_and_key(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "study.toml"
    path.write_text(text)
    try:
        load_study(path)
    except ScenarioError as err:
        msg = str(err)
        assert str(path) in msg, msg
        assert "key '" in msg or any(r in msg for r in FILE_LEVEL), msg
        COUNTS["refused"] += 1
    else:
        COUNTS["loaded"] += 1


def test_some_mutations_load_and_most_are_refused():
    """The fuzz above exercises both sides (it ran first: pytest keeps file order)."""
    assert COUNTS["loaded"] > 0 and COUNTS["refused"] > COUNTS["loaded"]
