"""The numba move of the obstacle-aware mutation (:mod:`habc_gym.operators.mutation`, Algorithm 4).
``geo`` is the problem's geometry argument (:attr:`habc_gym.geometry.model.Geometry.args`)."""

from __future__ import annotations

from numba import njit

from habc_gym.geometry.kernels import segment_check, segment_mindis_exact


@njit(cache=True)
def move_node(geo, pts, k, cos_t, sin_t, ratio):
    """Algorithm 4's move: node ``k`` shifted by ``ratio * clearance`` along ``(cos_t, sin_t)``.

    Returns ``(x, y, c1, c2)``: the new point and the clearances of its two segments (``c1 < 0``
    when the move is infeasible)."""
    x = pts[k, 0]
    y = pts[k, 1]
    radius = ratio * segment_mindis_exact(geo, x, y, x, y)
    nx = x + radius * cos_t
    ny = y + radius * sin_t
    c1 = segment_check(geo, pts[k - 1, 0], pts[k - 1, 1], nx, ny)
    if c1 < 0.0:
        return nx, ny, -1.0, -1.0
    c2 = segment_check(geo, nx, ny, pts[k + 1, 0], pts[k + 1, 1])
    if c2 < 0.0:
        return nx, ny, -1.0, -1.0
    return nx, ny, c1, c2
