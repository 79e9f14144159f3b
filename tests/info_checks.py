"""Comparison of step ``info`` dicts shared by the environment and vector-environment tests."""

from __future__ import annotations

import numpy as np


def assert_info_equal(a: dict, b: dict) -> None:
    """Same keys; arrays equal in values and dtype, other values equal and of the same type."""
    assert a.keys() == b.keys()
    for key in a:
        if isinstance(a[key], np.ndarray):
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
            assert a[key].dtype == b[key].dtype, key
        else:
            assert type(a[key]) is type(b[key]) and a[key] == b[key], key
