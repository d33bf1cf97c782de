"""The exact neck: the Voronoi diagram of the obstacle centres and the widest route over it.

Obstacles are points: the centres of occupied pixels and the ring just outside the image;
``clearance(x)`` is the distance from ``x`` to the nearest of them. The *neck* between two points
is the largest ``m`` such that a path joining them clears ``m`` everywhere (the most ``mindis``
any path between them can have). :class:`Voronoi` computes it exactly.

**Only boundary centres.** A *boundary* site is an obstacle centre (the ring's included) with a
free map pixel among its four neighbours. Let ``p`` be the nearest obstacle centre to a point
``x`` of the map, ``|x - p| > 0.707``. Then some coordinate of ``x - p`` exceeds 0.5 in size, the
neighbour of ``p`` a step that way is closer to ``x``, so it is free (and on the map, as ``x``
is): ``p`` is a boundary site. So wherever the clearance exceeds half a pixel's diagonal, the
boundary sites give the same clearance as all the obstacle centres. Every point on the edge of
the free pixels' union lies within 0.707 of a boundary site (an edge between a free and an
occupied pixel, or the image border with its ring pixel), so a path clearing more than that never
leaves the free pixels' union, where the two clearances agree.

**Retraction.** Take a path clearing ``m > 0.707`` and move each of its points ``x`` straight
away from its nearest site ``p`` until it meets the boundary of ``p``'s Voronoi cell. Inside the
cell the clearance is ``|x - p|``, so it only grows on the way; the map is continuous (a point on
a cell boundary stays put); it never crosses the edge of the free pixels (the clearance there is at
most 0.707). The moved path runs over the diagram's edges (*ridges*) from the start's image to
the goal's, clearing ``m`` all the way. Between two visits to diagram vertices it stays on one
ridge, so it crosses every ridge it uses whole, apart from the two ridges it starts and ends on:
a route over the diagram graph, with the start and the goal joined to the two ends of their
ridges at the point they land on, whose every ridge clears ``m``. Along the ridge between the
cells of sites ``p`` and ``q`` the clearance is the distance to ``p`` (or ``q``), so a ridge
clears the distance from ``p`` to its segment. Hence

    mindis <= neck = min(clearance(start), clearance(goal), widest route over the ridges)

for every path clearing more than 0.707, and the widest route itself is such a path (its
clearance along every ridge is what the ridge clears), so the neck is reached: it is exact
whenever it exceeds 0.707. Whether the start and the goal are joined at clearance ``C`` in the
plane is then the question ``C <= neck``: a route over the ridges clearing ``C`` clears every
lower level too.

**Building it.** Voronoi vertices are the circumcentres of the Delaunay triangles, and ridges are
dual to the Delaunay edges between two triangles: OpenCV's :class:`cv2.Subdiv2D` triangulates
(ten times faster than Qhull on the lattice's cocircular points). Eight guard points far outside
the map close every cell without changing the diagram over the map (no point of the map is as
far from its nearest site as from a guard). The triangulation is then checked to be Delaunay
edge by edge (no vertex strictly inside the circle of the triangle across an edge: locally
Delaunay everywhere is Delaunay), in exact integer arithmetic where floating point cannot decide;
where it is not, Qhull's (``scipy.spatial.Delaunay``) is taken and checked the same way, and a
diagram neither passes raises :class:`RuntimeError` (never seen). The widest route is
Kruskal's: ridges in decreasing clearance, joined in a union-find until start and goal meet.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import cv2
import numpy as np
from numba import njit

from habc_gym.geometry.distance import find_root
from habc_gym.geometry.kernels import HALF_DIAG

#: Guard points sit this many map sides (the longer) outside the ring around the map.
GUARD_MARGIN = 1.0


def boundary_sites(occupied: np.ndarray) -> np.ndarray:
    """``(n, 2)`` float64 ``(x, y)`` of the boundary sites (module docstring), ring included, in
    Z (Morton) order: consecutive sites lie close, which keeps the incremental triangulation's
    point location walks short (about 1.5 times faster than row-major order)."""
    occupied = np.asarray(occupied, dtype=bool)
    h, w = occupied.shape
    padded = np.ones((h + 4, w + 4), dtype=bool)  # the ring, and beyond it more obstacles
    padded[2:-2, 2:-2] = occupied
    free = ~padded
    inner = padded[1:-1, 1:-1]
    near_free = free[:-2, 1:-1] | free[2:, 1:-1] | free[1:-1, :-2] | free[1:-1, 2:]
    ys, xs = np.nonzero(inner & near_free)
    order = np.argsort(_spread(xs.astype(np.uint64)) | (_spread(ys.astype(np.uint64)) << np.uint64(1)), kind="stable")
    return np.column_stack([xs[order] - 1.0, ys[order] - 1.0])


def _spread(v: np.ndarray) -> np.ndarray:
    """The bits of ``v`` (< 2**32) spread to the even bit positions (Morton codes)."""
    for shift, mask in ((16, 0x0000FFFF0000FFFF), (8, 0x00FF00FF00FF00FF), (4, 0x0F0F0F0F0F0F0F0F),
                        (2, 0x3333333333333333), (1, 0x5555555555555555)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def _guards(h: int, w: int) -> np.ndarray:
    """The eight guard points: the corners and edge middles of a square ``GUARD_MARGIN`` map sides
    outside the ring (integers)."""
    g = int(math.ceil(GUARD_MARGIN * max(h, w))) + 4
    x0, x1, y0, y1 = -1 - g, w + g, -1 - g, h + g
    xm, ym = (x0 + x1) // 2, (y0 + y1) // 2
    return np.array([(x0, y0), (xm, y0), (x1, y0), (x1, ym), (x1, y1), (xm, y1), (x0, y1), (x0, ym)], dtype=np.float64)


def _triangulate_opencv(points: np.ndarray, lookup: np.ndarray) -> np.ndarray:
    """Delaunay triangles ``(t, 3)`` int64 of ``points`` (integers, all distinct; the sites, then the
    guards) by OpenCV; ``lookup`` is the site index at each padded map cell (-1: none)."""
    lo = points.min(axis=0) - 2
    hi = points.max(axis=0) + 2
    sub = cv2.Subdiv2D((int(lo[0]), int(lo[1]), int(hi[0] - lo[0]) + 1, int(hi[1] - lo[1]) + 1))
    sub.insert(points.astype(np.float32))
    tri = sub.getTriangleList()
    idx = _indices(tri, lookup, points[lookup.max() + 1:])
    if (idx < 0).any():
        raise RuntimeError("OpenCV's triangulation returned a vertex that is not an input point")
    return idx


@njit(cache=True)
def _indices(tri, lookup, guards):
    """The point index of every vertex of OpenCV's triangle list ``(t, 6)`` (x, y three times): a
    site through ``lookup`` (padded cell ``[y + 1, x + 1]``), a guard by its coordinates; -1 for
    anything else."""
    h, w = lookup.shape
    n_sites = lookup.max() + 1
    out = np.full((tri.shape[0], 3), -1, np.int64)
    for k in range(tri.shape[0]):
        for j in range(3):
            x, y = tri[k, 2 * j], tri[k, 2 * j + 1]
            c, r = int(x) + 1, int(y) + 1
            if 0 <= r < h and 0 <= c < w and x == c - 1 and y == r - 1:
                out[k, j] = lookup[r, c]
            else:
                for g in range(guards.shape[0]):
                    if guards[g, 0] == x and guards[g, 1] == y:
                        out[k, j] = n_sites + g
    return out


def _triangulate_qhull(points: np.ndarray, lookup: np.ndarray) -> np.ndarray:
    """Delaunay triangles ``(t, 3)`` int64 of ``points`` by Qhull."""
    from scipy.spatial import Delaunay

    return Delaunay(points).simplices.astype(np.int64)


#: int64 holds the in-circle determinant exactly for coordinates below this in size.
_EXACT_INT64 = 29_000


@njit(cache=True)
def _structure(points, tri):
    """Orient every triangle counter-clockwise and find each edge's two sides.

    Returns ``(tri, pairs, faces, across, status)``: the oriented triangles; every edge once as its
    two points (lower first), the triangles on either side and the vertex of each opposite the
    edge (-1 on the hull). ``status`` 0: fine; 1: a flat triangle; 2: an edge with three sides or
    one side twice (not a triangulation)."""
    t = tri.shape[0]
    n = points.shape[0]
    out = tri.copy()
    for k in range(t):
        a, b, c = out[k, 0], out[k, 1], out[k, 2]
        cross = ((points[b, 0] - points[a, 0]) * (points[c, 1] - points[a, 1])
                 - (points[b, 1] - points[a, 1]) * (points[c, 0] - points[a, 0]))
        if cross == 0:
            return out, np.empty((0, 2), np.int64), np.empty((0, 2), np.int64), np.empty((0, 2), np.int64), 1
        if cross < 0:
            out[k, 1], out[k, 2] = c, b
    # triangles around each vertex (CSR)
    count = np.zeros(n + 1, np.int64)
    for k in range(t):
        for j in range(3):
            count[out[k, j] + 1] += 1
    for v in range(n):
        if count[v + 1] == 0:
            return out, np.empty((0, 2), np.int64), np.empty((0, 2), np.int64), np.empty((0, 2), np.int64), 3
    start = np.cumsum(count)
    fill = start[:-1].copy()
    around = np.empty(3 * t, np.int64)
    for k in range(t):
        for j in range(3):
            v = out[k, j]
            around[fill[v]] = k
            fill[v] += 1
    # each directed edge (u, v) of triangle k; its twin (v, u) lies in a triangle around v
    m = 0
    pairs = np.empty((3 * t, 2), np.int64)
    faces = np.empty((3 * t, 2), np.int64)
    across = np.empty((3 * t, 2), np.int64)
    for k in range(t):
        for j in range(3):
            u, v, w = out[k, j], out[k, (j + 1) % 3], out[k, (j + 2) % 3]
            twin, twin_opp, seen = -1, -1, 0
            for i in range(start[v], start[v + 1]):
                q = around[i]
                for jj in range(3):
                    if out[q, jj] == v and out[q, (jj + 1) % 3] == u:
                        twin, twin_opp = q, out[q, (jj + 2) % 3]
                        seen += 1
            if seen > 1:
                return out, pairs[:0], faces[:0], across[:0], 2
            if twin >= 0 and twin < k:
                continue  # listed from the twin's side already
            pairs[m, 0], pairs[m, 1] = min(u, v), max(u, v)
            faces[m, 0], faces[m, 1] = k, twin
            across[m, 0], across[m, 1] = w, twin_opp
            m += 1
    return out, pairs[:m], faces[:m], across[:m], 0


@njit(cache=True)
def _in_circle_int(ax, ay, bx, by, cx, cy):
    a2 = ax * ax + ay * ay
    b2 = bx * bx + by * by
    c2 = cx * cx + cy * cy
    return ax * (by * c2 - b2 * cy) - ay * (bx * c2 - b2 * cx) + a2 * (bx * cy - by * cx)


@njit(cache=True)
def _delaunay_check(ipts, tri, faces, across, limit):
    """For each interior edge: 1 when the vertex across it lies strictly inside the circle of the
    (counter-clockwise) triangle on its other side, 0 when not, -1 when int64 cannot decide (a
    coordinate, relative to that vertex, of size ``limit`` or more)."""
    e = faces.shape[0]
    out = np.zeros(e, np.int64)
    for k in range(e):
        if faces[k, 1] < 0:
            continue
        t0 = faces[k, 0]
        d = across[k, 1]
        px, py = ipts[d, 0], ipts[d, 1]
        ax, ay = ipts[tri[t0, 0], 0] - px, ipts[tri[t0, 0], 1] - py
        bx, by = ipts[tri[t0, 1], 0] - px, ipts[tri[t0, 1], 1] - py
        cx, cy = ipts[tri[t0, 2], 0] - px, ipts[tri[t0, 2], 1] - py
        size = max(abs(ax), abs(ay), abs(bx), abs(by), abs(cx), abs(cy))
        if size >= limit:
            out[k] = -1
        elif _in_circle_int(ax, ay, bx, by, cx, cy) > 0:
            out[k] = 1
    return out


def _in_circle_violations(points: np.ndarray, tri: np.ndarray, faces: np.ndarray, across: np.ndarray) -> int:
    """How many interior edges fail the Delaunay test: the vertex across the edge strictly inside
    the circle through the triangle on its other side. Exact: the points are integers, and the
    determinant is taken in int64 (coordinates relative to that vertex below :data:`_EXACT_INT64`
    in size) or in Python's integers."""
    ipts = points.astype(np.int64)
    verdict = _delaunay_check(ipts, tri, faces, across, _EXACT_INT64)
    bad = int((verdict == 1).sum())
    for k in np.nonzero(verdict < 0)[0]:
        p = ipts[across[k, 1]]
        v = [int(x) for j in range(3) for x in ipts[tri[faces[k, 0], j]] - p]
        a2, b2, c2 = v[0] ** 2 + v[1] ** 2, v[2] ** 2 + v[3] ** 2, v[4] ** 2 + v[5] ** 2
        bad += v[0] * (v[3] * c2 - b2 * v[5]) - v[1] * (v[2] * c2 - b2 * v[4]) + a2 * (v[2] * v[5] - v[3] * v[4]) > 0
    return bad


@njit(cache=True)
def _circumcentres(points, tri):
    out = np.empty((tri.shape[0], 2))
    for k in range(tri.shape[0]):
        ax, ay = points[tri[k, 0], 0], points[tri[k, 0], 1]
        bx, by = points[tri[k, 1], 0] - ax, points[tri[k, 1], 1] - ay
        cx, cy = points[tri[k, 2], 0] - ax, points[tri[k, 2], 1] - ay
        d = 2.0 * (bx * cy - by * cx)
        b2 = bx * bx + by * by
        c2 = cx * cx + cy * cy
        out[k, 0] = ax + (cy * b2 - by * c2) / d
        out[k, 1] = ay + (bx * c2 - cx * b2) / d
    return out


@njit(cache=True)
def _point_segment(px, py, ax, ay, bx, by):
    """Distance from point ``p`` to segment ``a``-``b``."""
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    t = 0.0
    if den > 0.0:
        t = min(max(((px - ax) * dx + (py - ay) * dy) / den, 0.0), 1.0)
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


@njit(cache=True)
def _ridge_clearances(points, vertices, ridges, sites):
    out = np.empty(ridges.shape[0])
    for k in range(ridges.shape[0]):
        p = sites[k, 0]
        a, b = ridges[k, 0], ridges[k, 1]
        out[k] = _point_segment(points[p, 0], points[p, 1], vertices[a, 0], vertices[a, 1],
                                vertices[b, 0], vertices[b, 1])
    return out


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from point ``p`` to segment ``a``-``b``."""
    return float(_point_segment(float(p[0]), float(p[1]), float(a[0]), float(a[1]), float(b[0]), float(b[1])))


def _delaunay(points: np.ndarray, lookup: np.ndarray) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    """``(backend, triangles, pairs, faces)`` (:func:`_structure`) of the first triangulation that
    is Delaunay: OpenCV's, else Qhull's; RuntimeError when neither is."""
    for backend, triangulate in (("opencv", _triangulate_opencv), ("qhull", _triangulate_qhull)):
        try:
            found = triangulate(points, lookup)
        except (RuntimeError, cv2.error):  # a vertex that is no input point: try the next one
            continue
        tri, pairs, faces, across, status = _structure(points, found)
        if status == 0 and _in_circle_violations(points, tri, faces, across) == 0:
            return backend, tri, pairs, faces
    raise RuntimeError("no triangulation of the obstacle centres passed the Delaunay check")


@njit(cache=True)
def _widest(n_nodes, u, v, order, weight, s, g):
    """Kruskal over the edges ``(u, v)`` taken in ``order`` (decreasing ``weight``): the weight of
    the edge that first joins nodes ``s`` and ``g`` (their widest route's narrowest edge), ``-inf``
    when none does."""
    parent = np.arange(n_nodes)
    for k in order:
        a = find_root(parent, u[k])
        b = find_root(parent, v[k])
        if a != b:
            parent[a] = b
            if find_root(parent, s) == find_root(parent, g):
                return weight[k]
    return -np.inf


@dataclass(frozen=True)
class Landing:
    """Where a point lands on the diagram when moved away from its nearest site: ``point``, on the
    ridge ``ridge`` (an index into :attr:`Voronoi.ridges`), whose nearest site is ``site``."""

    point: np.ndarray
    ridge: int
    site: int


class Voronoi:
    """The Voronoi diagram of a map's boundary sites (module docstring).

    Attributes:
        sites: ``(n, 2)`` ``(x, y)`` of the boundary sites (the guards follow them in ``points``).
        vertices: ``(t, 2)`` the diagram's vertices (the Delaunay triangles' circumcentres).
        ridges: ``(e, 2)`` vertex indices of each ridge's two ends.
        ridge_sites: ``(e, 2)`` the two sites each ridge lies between.
        clearance: ``(e,)`` what each ridge clears (the distance from its sites to its segment).
        backend: ``"opencv"`` or ``"qhull"``, the triangulation that passed the Delaunay check.
    """

    def __init__(self, occupied: np.ndarray) -> None:
        occupied = np.asarray(occupied, dtype=bool)
        h, w = occupied.shape
        self.shape = (h, w)
        self.sites = boundary_sites(occupied)
        self.points = np.vstack([self.sites, _guards(h, w)])
        grid = np.full((h + 2, w + 2), -1, dtype=np.int32)
        grid[self.sites[:, 1].astype(np.int64) + 1, self.sites[:, 0].astype(np.int64) + 1] = np.arange(len(self.sites))
        self._grid = grid
        self.backend, tri, pairs, faces = _delaunay(self.points, grid)
        self.triangles = tri
        self.vertices = _circumcentres(self.points, tri)
        # ridges with a guard among their sites lie where a guard is as near as a site: off the map
        inner = (faces[:, 1] >= 0) & (pairs[:, 1] < len(self.sites))
        self.ridges = np.ascontiguousarray(faces[inner])
        self.ridge_sites = np.ascontiguousarray(pairs[inner])
        self.clearance = _ridge_clearances(self.points, self.vertices, self.ridges, self.ridge_sites)
        self._order = np.argsort(-self.clearance, kind="stable")

    # -- queries ----------------------------------------------------------------------------------
    def nearest_site(self, point: np.ndarray) -> tuple[int, float]:
        """The boundary site nearest to ``point`` (on the map) and its distance."""
        x, y = float(point[0]), float(point[1])
        h, w = self.shape
        radius = 2
        while True:
            r0, r1 = max(int(math.floor(y)) + 1 - radius, 0), min(int(math.ceil(y)) + 1 + radius, h + 1)
            c0, c1 = max(int(math.floor(x)) + 1 - radius, 0), min(int(math.ceil(x)) + 1 + radius, w + 1)
            ids = self._grid[r0:r1 + 1, c0:c1 + 1].ravel()
            ids = ids[ids >= 0]
            if len(ids):
                d = np.hypot(self.sites[ids, 0] - x, self.sites[ids, 1] - y)
                k = int(np.argmin(d))
                if d[k] <= radius - 1 or (r0 == 0 and c0 == 0 and r1 == h + 1 and c1 == w + 1):
                    return int(ids[k]), float(d[k])  # every site nearer lies in the window
            radius *= 2

    def _ridge(self, p: int, q: int) -> int:
        """The ridge between sites ``p`` and ``q`` (-1: they are not neighbours)."""
        hit = np.nonzero((self.ridge_sites[:, 0] == min(p, q)) & (self.ridge_sites[:, 1] == max(p, q)))[0]
        return int(hit[0]) if len(hit) else -1

    def land(self, point: np.ndarray) -> Landing:
        """Move ``point`` straight away from its nearest site until it meets that site's cell
        boundary (it stays put on a boundary)."""
        point = np.asarray(point, dtype=np.float64)
        p, _ = self.nearest_site(point)
        site = self.points[p]
        d = point - site
        # the site's Delaunay neighbours: the other vertices of its triangles
        rows = np.nonzero((self.triangles == p).any(axis=1))[0]
        nbrs = np.unique(self.triangles[rows])
        nbrs = nbrs[nbrs != p]
        qv = self.points[nbrs] - site
        along = qv @ d
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(along > 0, np.einsum("ij,ij->i", qv, qv) / (2.0 * along), np.inf)
        # the ray leaves the (convex) cell where it crosses the first bisector; where it leaves
        # through a vertex, any ridge there will do (a zero-length one included: its two ends are
        # the same vertex)
        k = int(np.argmin(t))
        return Landing(site + t[k] * d, self._ridge(p, int(nbrs[k])), p)

    def neck(self, start: np.ndarray, goal: np.ndarray) -> float:
        """The widest route over the ridges between where ``start`` and ``goal`` land (not capped by
        their own clearances; ``-inf`` when no route joins them; ``inf``, no cap, where a point
        lands off the map's ridges, which only a point clearing at most 0.707 can)."""
        ls, lg = self.land(start), self.land(goal)
        if ls.ridge < 0 or lg.ridge < 0:
            return math.inf
        nv = len(self.vertices)
        s_node, g_node = nv, nv + 1
        us, vs, ws = [], [], []
        for node, land in ((s_node, ls), (g_node, lg)):
            site = self.points[land.site]
            for end in self.ridges[land.ridge]:
                us.append(node)
                vs.append(int(end))
                ws.append(_segment_distance(site, land.point, self.vertices[end]))
        if ls.ridge == lg.ridge:
            us.append(s_node)
            vs.append(g_node)
            ws.append(_segment_distance(self.points[ls.site], ls.point, lg.point))
        u = np.concatenate([self.ridges[:, 0], np.array(us, dtype=np.int64)])
        v = np.concatenate([self.ridges[:, 1], np.array(vs, dtype=np.int64)])
        weight = np.concatenate([self.clearance, np.array(ws)])
        extra = np.argsort(-np.array(ws), kind="stable") + len(self.clearance)
        order = _merge_order(self.clearance, self._order, np.array(ws), extra)
        return float(_widest(nv + 2, u, v, order, weight, s_node, g_node))


def _merge_order(base: np.ndarray, base_order: np.ndarray, extra_w: np.ndarray, extra_idx: np.ndarray) -> np.ndarray:
    """``base_order`` (indices into ``base``, decreasing) with the few ``extra_idx`` edges (weights
    ``extra_w``, decreasing) merged in by weight."""
    sorted_base = -base[base_order]  # increasing
    pos = np.searchsorted(sorted_base, -np.sort(extra_w)[::-1], side="left")
    return np.insert(base_order, pos, extra_idx)


_DIAGRAMS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def diagram(field: object, occupied: np.ndarray) -> Voronoi:
    """The :class:`Voronoi` of a map, computed once per ``field`` (any weak-referenceable object
    standing for the map, such as its clearance field)."""
    built = _DIAGRAMS.get(field)
    if built is None:
        built = _DIAGRAMS[field] = Voronoi(occupied)
    return built


def exact_neck(vor: Voronoi, start: np.ndarray, goal: np.ndarray, start_clearance: float,
               goal_clearance: float) -> float:
    """The neck of the module docstring: ``min(clearance(start), clearance(goal), widest route)``,
    with the route's value raised to half a pixel's diagonal where it is below (below that the
    boundary sites alone do not decide; no path clearing more exists then)."""
    route = vor.neck(start, goal)
    return min(start_clearance, goal_clearance, max(route, HALF_DIAG))



@njit(cache=True)
def _update_cells(out, x, y, value):
    """Raise ``out`` to ``value`` at every cell whose closed square holds the point ``(x, y)`` (one,
    two on an edge, four at a corner; none off the map)."""
    h, w = out.shape
    cx = math.floor(x + 0.5)
    cy = math.floor(y + 0.5)
    on_x = (x + 0.5) == cx  # on the line between columns cx - 1 and cx
    on_y = (y + 0.5) == cy
    for c in (cx - 1, cx):
        if c == cx - 1 and not on_x:
            continue
        if c < 0 or c >= w:
            continue
        for r in (cy - 1, cy):
            if r == cy - 1 and not on_y:
                continue
            if r < 0 or r >= h:
                continue
            if value > out[r, c]:
                out[r, c] = value


@njit(cache=True)
def _ridge_cell_max(vertices, ridges, rsites, points, clearance, out, low, high):
    """Raise each cell of ``out`` (``(H, W)``) to the largest clearance along the ridges within
    its closed square: every ridge is cut where it crosses the lines between cells, and along
    each piece the clearance (the distance to the ridge's site, convex along a segment) is largest
    at one of its ends. Skipped: ridges whose both ends clear less than ``low`` (nothing on them
    clears ``low``) and ridges clearing ``high + 0.707`` or more (``clearance``: every cell they
    touch has a centre clearing ``high``)."""
    for k in range(ridges.shape[0]):
        if clearance[k] >= high + 0.7071067811865476:
            continue
        ax, ay = vertices[ridges[k, 0], 0], vertices[ridges[k, 0], 1]
        bx, by = vertices[ridges[k, 1], 0], vertices[ridges[k, 1], 1]
        px, py = points[rsites[k, 0], 0], points[rsites[k, 0], 1]
        da = math.hypot(ax - px, ay - py)
        db = math.hypot(bx - px, by - py)
        if da < low and db < low:
            continue
        dx, dy = bx - ax, by - ay
        # crossings with x = i + 0.5 and y = j + 0.5, in increasing t, merged
        if dx > 0:
            ix, sx = math.floor(ax + 0.5) + 0.5, 1.0
        else:
            ix, sx = math.ceil(ax + 0.5) - 0.5, -1.0
        if dy > 0:
            iy, sy = math.floor(ay + 0.5) + 0.5, 1.0
        else:
            iy, sy = math.ceil(ay + 0.5) - 0.5, -1.0
        t0, d0 = 0.0, da
        while True:
            tx = (ix - ax) / dx if dx != 0.0 else np.inf
            ty = (iy - ay) / dy if dy != 0.0 else np.inf
            if tx <= 0.0:
                ix += sx
                continue
            if ty <= 0.0:
                iy += sy
                continue
            t1 = min(tx, ty, 1.0)
            if t1 == tx:
                ix += sx
            if t1 == ty:
                iy += sy
            qx, qy = ax + t1 * dx, ay + t1 * dy
            if t1 == 1.0:
                qx, qy = bx, by
            d1 = math.hypot(qx - px, qy - py)
            tm = 0.5 * (t0 + t1)
            value = max(d0, d1)
            _update_cells(out, ax + tm * dx, ay + tm * dy, value)
            _update_cells(out, qx, qy, d1)
            if t0 == 0.0:
                _update_cells(out, ax, ay, da)
            if t1 >= 1.0:
                break
            t0, d0 = t1, d1


@njit(cache=True)
def _corner_bounds(near_y, near_x, out, wanted):
    """Raise each map cell of ``out`` to an upper bound of the clearance at each of its corners:
    the distance from the corner to the nearest obstacle of one of the four cells around it (any
    obstacle's distance bounds the clearance from above; the least of the four is taken). Only
    the corners of ``wanted`` cells."""
    h, w = out.shape
    for i in range(h + 1):
        for j in range(w + 1):
            if not ((i < h and j < w and wanted[i, j]) or (i > 0 and j < w and wanted[i - 1, j])
                    or (i < h and j > 0 and wanted[i, j - 1]) or (i > 0 and j > 0 and wanted[i - 1, j - 1])):
                continue
            qy, qx = i - 0.5, j - 0.5  # map coordinates of the corner
            best = np.inf
            for r in (i, i + 1):  # padded rows of the cells around it
                for c in (j, j + 1):
                    fy = near_y[r, c] - 1.0
                    fx = near_x[r, c] - 1.0
                    d = math.hypot(qx - fx, qy - fy)
                    if d < best:
                        best = d
            for r in (i - 1, i):
                for c in (j - 1, j):
                    if 0 <= r < h and 0 <= c < w and best > out[r, c]:
                        out[r, c] = best


def cell_max_clearance(vor: Voronoi, near_y: np.ndarray, near_x: np.ndarray, centre: np.ndarray,
                       low: float, high: float = np.inf) -> np.ndarray:
    """An upper bound of the largest clearance over each map cell's closed square, ``(H, W)``, as
    tight as the diagram allows for the levels from ``low`` (above 0.707) to ``high``: a cell is
    given the centre's clearance plus 0.707 where that is below ``low`` or its centre clears
    ``high`` (it is then out of every mask from ``low``, or in every mask up to ``high``).

    The clearance over a square is largest at a corner, at a diagram vertex inside it, or where a
    ridge crosses its border (inside a Voronoi cell it is the distance to one site, which has no
    maximum inside; along a ridge or an edge of the square it is convex on each piece between
    crossings). The ridges are walked across the cells (:func:`_ridge_cell_max`, exact: on the
    map, where a point clears more than 0.707, the boundary sites give the true clearance); each
    corner gets the distance to the nearest obstacle of one of its four cells (an upper bound;
    ``near_y``, ``near_x``: the padded feature transform). The result is never above the cell
    centre's clearance (``centre``) plus 0.707 and never below it."""
    h, w = centre.shape
    out = np.full((h, w), -np.inf)
    _ridge_cell_max(vor.vertices, vor.ridges, vor.ridge_sites, vor.points, vor.clearance, out, float(low),
                    float(high))
    wanted = (centre + HALF_DIAG >= low) & (centre < high)
    _corner_bounds(near_y, near_x, out, wanted)
    np.maximum(out, centre, out=out)
    np.minimum(out, centre + HALF_DIAG, out=out)
    out[~wanted] = centre[~wanted] + HALF_DIAG
    return out
