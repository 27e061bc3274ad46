"""mjatt.schema: the one language of every user input — scenario keys, law parameters, scene and sweep
files: each kind's checks and words, "did you mean", and the TOML writer."""

import math
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mjatt.controllers.base import Param
from mjatt.errors import ParamError
from mjatt.schema import Field, check_table, field, suggest, to_toml, toml_value


def test_laws_and_scenarios_share_the_field():
    assert Param is Field
    assert field(("pos", 1.0, "doc")) == Field("float", 1.0, "doc", low=0.0, strict_low=True)


@pytest.mark.parametrize("spec, value, out", [
    (Field("float"), 3, 3.0),
    (Field("int", low=1), 4, 4),
    (Field("bool"), True, True),
    (Field("str", choices=("a", "b")), "b", "b"),
    (Field("vec3"), 2.0, [2.0, 2.0, 2.0]),                 # a law's vec3: one number broadcasts
    (field("vec3"), [1, 2, 3], [1.0, 2.0, 3.0]),           # a scenario's vec3 does not
    (Field("vec", size=4, broadcast=True), 0.5, [0.5] * 4),
    (field("quat"), [2.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]),
    (field("quat"), [1e308, 0.0, 0.0, 1e308], [1 / 2 ** 0.5, 0.0, 0.0, 1 / 2 ** 0.5]),  # squares overflow: scaled
    (field("quat"), [1e-200, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]),              # squares underflow
    (field("inertia"), [1.0, 2.0, 3.0], [[1.0, 0, 0], [0, 2.0, 0], [0, 0, 3.0]]),
    (field("strlist"), ["a=1"], ["a=1"]),
])
def test_canonical_values(spec, value, out):
    got = spec.coerce("k", value)
    assert (got.tolist() if isinstance(got, np.ndarray) else got) == out


@pytest.mark.parametrize("spec, value, words", [
    (field("pos"), 0.0, "a number > 0"),
    (field("nonneg"), -1.0, "a number >= 0"),
    (field("int"), -1, "an integer >= 0"),
    (field("int"), 1.5, "an integer >= 0"),
    (field("float"), math.inf, "a number"),
    (field("float"), True, "a number"),
    (field("vec3"), 1.0, "a list of 3 numbers"),
    (Field("vec3", low=0.0), [1.0, -1.0, 1.0], "a number or a list of 3 numbers, each >= 0"),
    (field("vec3pos"), [1.0, 0.0, 1.0], "a list of 3 numbers, each > 0"),
    (field("quat"), [0, 0, 0, 0], "a list of 4 numbers (w, x, y, z), not all 0"),
    (field("inertia"), [[1, 2, 0], [0, 1, 0], [0, 0, 1]], "symmetric positive-definite"),
    (Field("float", low=1.0, high=2.0), 3.0, "a number >= 1 and <= 2"),
    (Field("str", choices=("serial", "local")), "locl", "one of 'serial', 'local'"),
])
def test_one_line_naming_key_value_and_what_is_allowed(spec, value, words):
    with pytest.raises(ParamError) as e:
        spec.coerce("table.key", value)
    line = str(e.value)
    assert line.startswith(f"table.key = {value!r} is not allowed") and words in line and "\n" not in line


def test_did_you_mean():
    assert suggest("durration", ["duration", "seed"]) == " (did you mean 'duration'?)"
    assert suggest("zzz", ["duration"]) == ""
    with pytest.raises(ParamError, match=r"'locl' is not allowed \(did you mean 'local'\?\)"):
        Field("str", choices=("serial", "local")).coerce("backend", "locl")


def test_check_table_defaults_unknown_keys_and_optional_keys():
    schema = {"a": ("pos", 1.0, ""), "b": ("vec3", None, "optional: absent stays absent")}
    assert check_table({}, schema, "plant") == {"a": 1.0}
    assert check_table({"b": [1, 2, 3]}, schema, "plant") == {"a": 1.0, "b": [1.0, 2.0, 3.0]}
    with pytest.raises(ParamError, match=r"unknown key plant\.aa \(did you mean 'a'\?\); allowed in \[plant\]: a, b"):
        check_table({"aa": 1}, schema, "plant")


def _lists_of(inner):
    return st.lists(inner, max_size=3)


values = st.recursive(
    st.one_of(st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=False),
              st.text(st.characters(blacklist_categories=("Cs",)), max_size=8)),
    _lists_of, max_leaves=6)


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.from_regex(r"[a-z_][a-z0-9_]{0,6}", fullmatch=True), values, max_size=4),
       st.dictionaries(st.from_regex(r"[a-z_][a-z0-9_]{0,6}", fullmatch=True), values, max_size=3))
def test_toml_writer_round_trips(top, table):
    data = dict(top)
    data["t"] = table
    assert tomllib.loads(to_toml(data)) == data


def test_toml_values_nan_and_inf():
    assert tomllib.loads("v = " + toml_value([math.inf, -math.inf]))["v"] == [math.inf, -math.inf]
    assert math.isnan(tomllib.loads("v = " + toml_value(math.nan))["v"])
