"""The capillary laws' inline fmax/fmin give the C library's results, bit for bit.

The laws take fmax and fmin as inline selects (cpp/wetdem/fminmax.hpp) instead of calls into
libm, and promise the same results for every input, so that the state of a wet scene keeps its
bits. Reference: the C library's fmax and fmin, called from the same compiled module. Signed
zeros and NaNs are where a plain ``x > y ? x : y`` would differ.
"""

import itertools
import math
import struct

import pytest

from wetdem import _core

SPECIAL = [0.0, -0.0, 1.0, -1.0, 2.5e-300, -7.0e300, math.inf, -math.inf, math.nan, -math.nan,
           5e-324, 1.0 + 2.0**-52]  # fmt: skip


def bits(x):
    return struct.pack("<d", x)


@pytest.mark.parametrize("x, y", list(itertools.product(SPECIAL, repeat=2)))
def test_inline_fmax_fmin_match_libm(x, y):
    fmax_num, fmax_c, fmin_num, fmin_c = _core.capillary.fminmax(x, y)
    if math.isnan(fmax_c):  # both NaN: any NaN (its sign and payload are unspecified)
        assert math.isnan(fmax_num)
    else:
        assert bits(fmax_num) == bits(fmax_c), (x, y, fmax_num, fmax_c)
    if math.isnan(fmin_c):
        assert math.isnan(fmin_num)
    else:
        assert bits(fmin_num) == bits(fmin_c), (x, y, fmin_num, fmin_c)


def test_reference_is_not_a_plain_select():
    # the cases that make the test able to fail: a select without the NaN rule returns the NaN
    _, fmax_c, _, fmin_c = _core.capillary.fminmax(1.0, math.nan)
    assert fmax_c == 1.0 and fmin_c == 1.0
