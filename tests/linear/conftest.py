"""Fixtures of the linear/ tests."""

from __future__ import annotations

import copy

import pytest

from data_file_edits import RQ4A_DOC  # tests/linear/data_file_edits.py


@pytest.fixture
def doc() -> dict:
    """A fresh, editable copy of the parsed RQ-4A data file."""
    return copy.deepcopy(RQ4A_DOC)
