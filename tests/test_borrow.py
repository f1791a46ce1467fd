"""Borrowed views (engine/borrow.py): the same memory and type without a reference count."""

from typing import NamedTuple

import numba
import numpy as np
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from beltdrive.engine.borrow import borrowed, keep_alive


class _Pack(NamedTuple):
    a: np.ndarray
    n: int
    x: float
    nested: tuple
    flag: bool


def _pack():
    return _Pack(np.arange(4.0), 3, 2.5, (np.zeros((2, 3)), np.ones(5, dtype=np.int64)), True)


@njit
def _write_through(p):
    b = borrowed(p)
    b.a[1] = 5.0
    b.nested[0][1, 2] = 3.0
    b.nested[1][4] = -7
    return b.n, b.x, b.flag, b.a.sum(), b.nested[0].shape[1], b.nested[1].strides[0]


@njit
def _same(p):
    return borrowed(p)


@intrinsic
def _counted(typingctx, arr):
    """Whether the array carries a reference count (a non-null meminfo pointer)."""

    def codegen(context, builder, signature, args):
        a = context.make_array(arr)(context, builder, value=args[0])
        return builder.icmp_unsigned("!=", a.meminfo, cgutils.get_null_value(a.meminfo.type))

    return types.boolean(arr), codegen


@njit
def _counts(n):
    own = np.arange(float(n))
    view = borrowed(own)
    s = 0.0
    for i in range(view.shape[0]):
        s += view[i]
    counted = (_counted(own), _counted(view))
    keep_alive(own)
    return counted, s


def test_views_write_through_to_the_owner_and_keep_scalars():
    p = _pack()
    n, x, flag, total, ncol, stride = _write_through(p)
    assert (n, x, flag, ncol, stride) == (3, 2.5, True, 3, 8)
    assert total == 0.0 + 5.0 + 2.0 + 3.0
    assert p.a[1] == 5.0 and p.nested[0][1, 2] == 3.0 and p.nested[1][4] == -7


def test_the_type_is_unchanged():
    p = _pack()
    q = _same(p)
    assert numba.typeof(q) == numba.typeof(p)
    assert np.shares_memory(q.a, p.a) and np.shares_memory(q.nested[0], p.nested[0])
    np.testing.assert_array_equal(q.nested[1], p.nested[1])


def test_a_view_skips_the_count_and_reads_its_owner():
    (owner_counted, view_counted), total = _counts(1000)
    assert owner_counted and not view_counted
    assert total == 999 * 1000 / 2


def test_uncompiled_identity():
    p = _pack()
    assert borrowed(p) is p  # called from Python: the plain function
    assert keep_alive(p) is None
