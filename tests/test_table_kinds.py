"""captive._table: a plain table's dtype kinds are pandas' own, its checks those of its values."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd
import pytest

from captive._table import Table, column_kind

ATOMS = [1.5, np.float64(2.0), np.float32(1.0), True, np.bool_(False), 3, np.int64(4),
         np.int32(5), None, "a", [1]]


def test_column_kind_is_the_kind_pandas_gives_the_values():
    # (an empty column is "O" here, float64 in pandas 3: no value is written either way)
    for size in range(1, 4):
        for values in itertools.product(ATOMS, repeat=size):
            expected = pd.DataFrame({"c": list(values)})["c"].dtype.kind
            assert column_kind(list(values)) == expected, values


@pytest.mark.parametrize(("values", "row"), [
    ([1.0, None, 2.0], None), ([1.0, None, -math.inf, math.inf], 2), ([math.inf], 0),
    ([None, "a", math.nan], None), (np.array([0.0, np.inf]), 1), (np.array([1.0, np.nan]), None),
    ([np.float64(1.0), np.float64(-np.inf)], 1),
])
def test_first_infinite_is_the_row_of_the_first_infinity(values, row):
    table = Table({"x": values}, {"x": "f"})
    assert table.first_infinite("x") == row
