"""A value per file computed bottom-up over the include graph: from the values of the files it
includes, each file once, without recursion (include chains may be thousands of files long).

Used for include closures (``includes.py``), the names an include subtree can read and the height of
its include chains (``flatten.py``, ``cpp/subtrees.py``).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable
from typing import TypeVar

__all__ = ["bottom_up"]

V = TypeVar("V")


def bottom_up(root: Hashable, children: Callable[[Hashable], Iterable[Hashable]],
              combine: Callable[[Hashable, list], V], done: dict, missing=None) -> V:
    """``done[root]``, made (with every value below it not in ``done`` yet) as
    ``combine(node, [done[child] for child in children(node)])`` in post-order.

    A child met again while its own children are still pending — a cycle — gives ``missing``
    instead of a value, so a walk over a graph with cycles ends (callers pick a ``missing`` that
    makes the result conservative).

    Examples:
        >>> kids = {"a": ["b", "c"], "b": ["c"], "c": []}
        >>> bottom_up("a", kids.__getitem__, lambda n, vs: 1 + max(vs, default=0), {})
        3
        >>> bottom_up("x", {"x": ["y"], "y": ["x"]}.__getitem__, lambda n, vs: [n, *vs], {}, missing="...")
        ['x', ['y', '...']]
    """
    stack = [root]
    opened: dict[Hashable, list] = {}
    while stack:
        node = stack[-1]
        if node in done:
            stack.pop()
            continue
        kids = opened.get(node)
        if kids is None:
            kids = opened[node] = list(children(node))
            pending = [k for k in kids if k not in done and k not in opened]
            if pending:
                stack.extend(pending)
                continue
        done[node] = combine(node, [done.get(k, missing) for k in kids])
        stack.pop()
    return done[root]
