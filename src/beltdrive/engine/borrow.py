"""Borrowed arrays: views without reference counting, for the tuples of arrays the stages pass on.

Every array a compiled function receives in a tuple (a :class:`~beltdrive.engine.model.Model`, a
:class:`~beltdrive.engine.bodies.BodyState`, the contact kinematics, the LCP) carries a reference
count, which Numba raises and lowers with an atomic operation (``NRT_incref``/``NRT_decref``)
each time the tuple is bound to a variable, passed to a function or inlined; its optimisation pass
removes only some of these pairs.  On the paper's drive these operations took about a fifth of a
right-hand side (measured with ``benchmarks/refcount_share.py``).

:func:`borrowed` returns the same value with each array replaced by a view of the same memory
whose reference-count pointer is null: Numba then skips the count (``NRT_incref`` returns at once
on a null pointer).  The types are unchanged, so the code that receives a borrowed value compiles
and computes exactly as before.  A borrowed view does not keep its memory alive: the owner (the
value it was made from) must stay alive while the view is used, which :func:`keep_alive` marks
after the last use.  Uncompiled (``NUMBA_DISABLE_JIT=1``) both are the identity.
"""

from __future__ import annotations

from numba import types
from numba.extending import intrinsic, overload

__all__ = ["borrowed", "keep_alive"]


@intrinsic
def _borrow_array(typingctx, arr):
    """A view of ``arr`` (same data, shape, strides and type) with a null reference count."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        src = context.make_array(arr)(context, builder, value=args[0])
        out = context.make_array(arr)(context, builder)
        context.populate_array(out, data=src.data, shape=src.shape, strides=src.strides,
                               itemsize=src.itemsize, meminfo=None)
        return out._getvalue()

    return arr(arr), codegen


def borrowed(x):
    """``x`` (an array, a tuple or named tuple of arrays and scalars, nested) with every array a
    borrowed view (no reference counting); see the module notes.  Identity when not compiled."""
    return x


def keep_alive(owner):
    """Marks ``owner`` (the value borrowed views were made from) as used here, so that it is not
    released before this point (compiled code releases a value after its last use).  Does
    nothing."""
    return None


def _tuple_impl(n: int, cls=None):
    items = ", ".join(f"borrowed(x[{i}])" for i in range(n))
    src = (f"def impl(x):\n    return cls({items})\n" if cls is not None
           else f"def impl(x):\n    return ({items}{',' if n == 1 else ''})\n")
    ns = {"cls": cls, "borrowed": borrowed}
    exec(src, ns)  # noqa: S102 (code generated from the tuple's length only)
    return ns["impl"]


@overload(borrowed)
def _ol_borrowed(x):
    if isinstance(x, types.Array):
        return lambda x: _borrow_array(x)
    if isinstance(x, types.BaseNamedTuple):
        return _tuple_impl(len(x), x.instance_class)
    if isinstance(x, types.BaseTuple):
        return _tuple_impl(len(x)) if len(x) else (lambda x: x)
    return lambda x: x


@overload(keep_alive)
def _ol_keep_alive(owner):
    return lambda owner: None
