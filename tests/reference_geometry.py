"""The test suite's own brute-force reference: map reading, feasibility, exact ``mindis`` and the objective.

Plain numpy (opencv only to decode images, pyyaml only for ROS map YAML), written from the project's
reading of the paper alone (docs/paper.md) and importing nothing from ``habc_gym``, so the tests judge the
planner by an independent measure in any clone. It is slow and obviously correct; the numba kernels must
agree with it.

Geometry (docs/paper.md): ``x`` is the column, ``y`` the row, the origin at the centre of the top-left pixel.
The obstacles are the centres of the occupied pixels plus a ring of virtual occupied pixels just outside the
image. ``mindis`` is the exact minimum over the continuous polyline of the distance to the nearest obstacle
centre, i.e. the minimum of exact point-segment distances. A path is feasible when ``mindis >= min_clearance``
(to 1e-9: a path that grazes at exactly ``min_clearance`` is feasible).

Same interface (``load_grid``, ``obstacle_points``, ``exact_mindis``, ``max_turn``, ``check``) as the
external checker ``tools/check_path.py`` that the ``external`` tests of ``tests/test_reference_geometry.py``
compare it with where that file exists. ``check`` is stricter than that tool about reported figures: they
must agree to 1e-9 (relative), since the planner's figures are exact.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: The objective's weights (Table 2): w1 * Length + w2 / mindis + w3 * Smoothness.
W_LENGTH, W_SAFETY, W_SMOOTH = 0.002, 7.65, 1.0
#: Reported figures must agree with the reference to this (relative, absolute below 1).
REPORT_TOL = 1e-9
#: Moving AI characters a robot may pass; every other character blocks.
MOVINGAI_PASSABLE = frozenset(".GS")


# -- maps --------------------------------------------------------------------------------------------
def load_grid(path: Path, unknown_occupied: bool = True) -> np.ndarray:
    """Boolean grid (True = obstacle, indexed ``[y, x]``) of a ``.npy``, Moving AI ``.map``, ROS YAML
    (image beside it) or bare image (PNG/PGM/BMP, read with map_server's defaults)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return np.asarray(np.load(path), dtype=bool)
    if suffix == ".map":
        lines = [line.rstrip("\r") for line in path.read_text(encoding="latin-1").split("\n")]
        rows = [line for line in lines[lines.index("map") + 1:] if line]
        return np.array([[ch not in MOVINGAI_PASSABLE for ch in row] for row in rows], dtype=bool)
    negate, occupied_thresh, free_thresh = 0, 0.65, 0.196
    if suffix in (".yaml", ".yml"):
        import yaml

        meta = yaml.safe_load(path.read_text())
        negate = int(meta.get("negate", 0))
        occupied_thresh = float(meta.get("occupied_thresh", occupied_thresh))
        free_thresh = float(meta.get("free_thresh", free_thresh))
        path = path.parent / meta["image"]
    value = _grey(path)
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    occupied = p > occupied_thresh
    unknown = ~occupied & ~(p < free_thresh)
    return occupied | unknown if unknown_occupied else occupied


def _grey(path: Path) -> np.ndarray:
    """The image's grey values as floats (colour channels averaged, alpha ignored)."""
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise ValueError(f"{path}: not a readable image")
    image = image.astype(np.float64)
    return image[..., :3].mean(axis=2) if image.ndim == 3 else image


def obstacle_points(grid: np.ndarray) -> np.ndarray:
    """``(m, 2)`` centres ``(x, y)`` of the occupied pixels and of the virtual ring around the image."""
    grid = np.asarray(grid, dtype=bool)
    h, w = grid.shape
    ys, xs = np.nonzero(grid)
    ring_x = np.concatenate([np.arange(-1, w + 1), np.arange(-1, w + 1), np.full(h, -1), np.full(h, w)])
    ring_y = np.concatenate([np.full(w + 2, -1), np.full(w + 2, h), np.arange(h), np.arange(h)])
    return np.column_stack([np.concatenate([xs, ring_x]), np.concatenate([ys, ring_y])]).astype(np.float64)


# -- distances ---------------------------------------------------------------------------------------
def point_segment_distances(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Exact Euclidean distances from each of ``points`` to the closed segment a-b (a point when a == b)."""
    ab = b - a
    denom = float(ab @ ab)
    rel = points - a
    t = np.zeros(len(points)) if denom == 0.0 else np.clip(rel @ ab / denom, 0.0, 1.0)
    gap = rel - t[:, None] * ab
    return np.sqrt((gap * gap).sum(axis=1))


def segment_mindis(a: np.ndarray, b: np.ndarray, by_x: np.ndarray) -> float:
    """Exact distance from segment a-b to the nearest of the obstacle centres ``by_x`` (sorted by x).

    The nearest obstacle of the segment is no farther than ``a``'s nearest one, at ``r``; so it lies in
    the segment's bounding box grown by ``r``, and only the centres in that box are measured exactly."""
    r = float(np.sqrt(((by_x - a) ** 2).sum(axis=1).min()))
    lo = np.minimum(a, b) - r - 1e-9
    hi = np.maximum(a, b) + r + 1e-9
    near = by_x[np.searchsorted(by_x[:, 0], lo[0], "left"):np.searchsorted(by_x[:, 0], hi[0], "right")]
    near = near[(near[:, 1] >= lo[1]) & (near[:, 1] <= hi[1])]
    return min(r, float(point_segment_distances(a, b, near).min())) if len(near) else r


def exact_mindis(path: np.ndarray, points: np.ndarray) -> float:
    """Exact ``mindis`` of the polyline ``path`` (one point: that point's clearance) to ``points``."""
    path = np.asarray(path, dtype=np.float64)
    by_x = np.asarray(points, dtype=np.float64)
    by_x = by_x[np.argsort(by_x[:, 0], kind="stable")]
    if len(path) == 1:
        return segment_mindis(path[0], path[0], by_x)
    return min(segment_mindis(a, b, by_x) for a, b in zip(path[:-1], path[1:], strict=True))


def brute_mindis(path: np.ndarray, points: np.ndarray) -> float:
    """``exact_mindis`` with no pruning at all: every segment against every obstacle centre."""
    path = np.asarray(path, dtype=np.float64)
    pairs = [(path[0], path[0])] if len(path) == 1 else zip(path[:-1], path[1:], strict=True)
    return min(float(point_segment_distances(a, b, np.asarray(points, float)).min()) for a, b in pairs)


# -- the objective's terms ----------------------------------------------------------------------------
def length(path: np.ndarray) -> float:
    """Sum of the segment lengths."""
    return float(np.linalg.norm(np.diff(np.asarray(path, dtype=np.float64), axis=0), axis=1).sum())


def max_turn(path: np.ndarray) -> float:
    """Smoothness: the largest turning angle between consecutive non-zero segments (0 for fewer than two)."""
    seg = np.diff(np.asarray(path, dtype=np.float64), axis=0)
    seg = seg[np.linalg.norm(seg, axis=1) > 0]
    if len(seg) < 2:
        return 0.0
    u, v = seg[:-1], seg[1:]
    cos = (u * v).sum(axis=1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
    return float(np.arccos(np.clip(cos, -1.0, 1.0)).max())


def objective(path_length: float, mindis: float, smoothness: float) -> float:
    """``f`` by Eq. 3-9 and Table 2 (infinite where the path touches an obstacle centre)."""
    return W_LENGTH * path_length + W_SAFETY / mindis + W_SMOOTH * smoothness if mindis > 0 else math.inf


def check(grid: np.ndarray, result: dict, min_clearance: float = 1.0) -> dict:
    """Judge ``result`` (at least ``{"path": [[x, y], ...]}``; ``start``, ``goal``, ``objective``,
    ``length``, ``mindis``, ``smoothness`` compared where given) on ``grid``.

    Returns ``ok`` (feasible and every given figure agrees), ``feasible``, the true ``objective``,
    ``length``, ``mindis``, ``smoothness``, ``vertices`` and the ``problems`` found, one line each."""
    path = np.asarray(result["path"], dtype=np.float64)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) < 2 or not np.isfinite(path).all():
        return {"ok": False, "feasible": False, "problems": ["path is not a list of >= 2 finite [x, y] points"]}
    problems = []
    for name, end in (("start", path[0]), ("goal", path[-1])):
        if name in result and np.linalg.norm(np.asarray(result[name], dtype=np.float64) - end) > 1e-9:
            problems.append(f"path does not {'begin' if name == 'start' else 'end'} at {name} {result[name]}")
    truth = {"length": length(path), "mindis": exact_mindis(path, obstacle_points(grid)), "smoothness": max_turn(path)}
    truth["objective"] = objective(truth["length"], truth["mindis"], truth["smoothness"])
    feasible = truth["mindis"] >= min_clearance - 1e-9
    if not feasible:
        problems.append(f"path comes within {truth['mindis']:.6f} px of an obstacle (minimum {min_clearance})")
    for key in ("objective", "length", "mindis", "smoothness"):
        value = result.get(key)
        if key not in result:
            continue
        if value is None or not math.isfinite(float(value)):
            problems.append(f"reported {key} is {value}")
        elif abs(float(value) - truth[key]) > REPORT_TOL * max(1.0, abs(truth[key])):
            problems.append(f"reported {key} {float(value)!r} but it is {truth[key]!r}")
    return {"ok": not problems, "feasible": feasible, **truth, "vertices": len(path), "problems": problems}
