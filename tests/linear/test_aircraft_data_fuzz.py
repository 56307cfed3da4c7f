"""Property: whatever is wrong with a data file, only DataFileError comes out.

Random malformed documents (values replaced by values of random types,
keys deleted, tables replaced), the same written to TOML files, random
bytes and byte-level corruptions of the real file: ``parse_aircraft`` and
``load_aircraft`` either return an AircraftData or raise DataFileError, never
another exception (TypeError, KeyError, ZeroDivisionError, OverflowError...).
"""

from __future__ import annotations

import copy
import datetime as dt
import tomllib
import warnings
from importlib import resources

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rq4verify.linear.aircraft_data import AircraftData, DataFileError, load_aircraft, parse_aircraft
from test_aircraft_data_writer import dumps

RQ4A_TEXT = resources.files("rq4verify.linear").joinpath("data/rq4a.toml").read_text(encoding="utf-8")
RQ4A_BYTES = RQ4A_TEXT.encode("utf-8")
RQ4A_DOC = tomllib.loads(RQ4A_TEXT)


def _paths(table: dict, prefix=()):
    """Every key path of the document, tables and leaves, value-table keys included."""
    for k, v in table.items():
        yield (*prefix, k)
        if isinstance(v, dict):
            yield from _paths(v, (*prefix, k))


PATHS = sorted(_paths(RQ4A_DOC))

# values TOML can hold (so the same documents can be written to files)
_scalars = st.one_of(
    st.booleans(),
    st.integers(),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, -1e308, 2.0, 90.0, 1.0, 0.026, -0.051]),
    st.text(max_size=12),
    st.sampled_from(["derived", "per_deg", "body", "stability", "integral_xz_dm",
                     "negative_integral_xz_dm", "seed", "mission", ""]),
    st.dates(min_value=dt.date(1, 1, 1)),
)
_values = st.recursive(
    _scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=3),
        st.dictionaries(st.sampled_from(["value", "source", "note", "x", "altitude_m",
                                         "speed_kt"]), inner, max_size=3)),
    max_leaves=6)

_mutation = st.one_of(
    st.tuples(st.just("set"), st.sampled_from(PATHS), _values),
    st.tuples(st.just("delete"), st.sampled_from(PATHS), st.none()),
    st.tuples(st.just("add"), st.sampled_from(PATHS), _values),
)


def _mutate(doc: dict, mutations) -> dict:
    doc = copy.deepcopy(doc)
    for kind, path, value in mutations:
        table = doc
        for p in path[:-1]:
            if not isinstance(table, dict) or p not in table:
                break
            table = table[p]
        else:
            if not isinstance(table, dict):
                continue
            key = path[-1]
            if kind == "set":
                table[key] = value
            elif kind == "delete":
                table.pop(key, None)
            elif isinstance(table.get(key), dict):       # "add": a new key inside a table
                table[key]["extra_" + str(abs(hash(str(value))) % 97)] = value
            else:
                table[key + "_x"] = value
    return doc


def _only_data_file_error(fn, *args):
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # a RuntimeWarning (overflow) is a bug too
        try:
            result = fn(*args)
        except DataFileError as exc:
            assert str(exc), "empty message"
            assert "\n" not in str(exc), f"multi-line message: {exc!r}"
            return None
    assert isinstance(result, AircraftData)
    return result


_settings = settings(max_examples=300, deadline=None,
                     suppress_health_check=[HealthCheck.function_scoped_fixture,
                                            HealthCheck.too_slow])


@_settings
@given(st.lists(_mutation, min_size=1, max_size=4))
def test_mutated_documents_raise_only_data_file_error(mutations):
    _only_data_file_error(parse_aircraft, _mutate(RQ4A_DOC, mutations), "fuzz.toml")


@_settings
@given(st.lists(_mutation, min_size=1, max_size=4))
def test_mutated_files_raise_only_data_file_error(tmp_path_factory, mutations):
    path = tmp_path_factory.mktemp("fuzz") / "mutated.toml"
    path.write_text(dumps(_mutate(RQ4A_DOC, mutations)), encoding="utf-8")
    _only_data_file_error(load_aircraft, path)


@_settings
@given(st.binary(max_size=400))
def test_random_bytes_raise_data_file_error(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "random.toml"
    path.write_bytes(data)
    assert _only_data_file_error(load_aircraft, path) is None


@_settings
@given(st.lists(st.tuples(st.integers(0, len(RQ4A_BYTES) - 1), st.binary(max_size=3),
                          st.integers(0, 4)), min_size=1, max_size=3))
def test_corrupted_rq4a_file_raises_only_data_file_error(tmp_path_factory, edits):
    data = bytearray(RQ4A_BYTES)
    for pos, insert, remove in edits:           # replace `remove` bytes at pos by `insert`
        pos = min(pos, len(data))
        data[pos:pos + remove] = insert
    path = tmp_path_factory.mktemp("fuzz") / "corrupt.toml"
    path.write_bytes(bytes(data))
    _only_data_file_error(load_aircraft, path)


@pytest.mark.parametrize("doc", [None, 1, "x", [], {}, {"schema_version": 1}],
                         ids=["None", "int", "str", "list", "empty", "version-only"])
def test_degenerate_documents(doc):
    with pytest.raises(DataFileError):
        parse_aircraft(doc)
