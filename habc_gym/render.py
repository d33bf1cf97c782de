"""Pictures: the paper's Fig. 9 style path figure (matplotlib) and fast RGB frames (OpenCV)."""

from __future__ import annotations

import os
from collections.abc import Sequence

import cv2
import numpy as np

from habc_gym.grid.gridmap import GridMap

FREE_RGB = (255, 255, 255)
OCCUPIED_RGB = (40, 40, 40)
UNKNOWN_RGB = (200, 200, 200)


def map_rgb(grid: GridMap) -> np.ndarray:
    """``(H, W, 3)`` uint8 picture of the map: white free, dark obstacles, grey unknown."""
    img = np.empty((grid.height, grid.width, 3), dtype=np.uint8)
    img[:] = FREE_RGB
    img[grid.occupied] = OCCUPIED_RGB
    img[grid.occupied & grid.unknown] = UNKNOWN_RGB
    return img


def draw_frame(grid: GridMap, best: np.ndarray | None = None, population: Sequence[np.ndarray] = (),
               start: Sequence[float] | None = None, goal: Sequence[float] | None = None,
               size: int | None = None, base: np.ndarray | None = None) -> np.ndarray:
    """An RGB frame: map, population paths (light blue), best path (blue), start and goal.

    Args:
        size: output side in pixels (the frame is square-scaled); None keeps the map's size.
        base: a cached :func:`map_rgb` of ``grid`` (saves work when drawing many frames).
    """
    img = (map_rgb(grid) if base is None else base).copy()
    scale = 1.0
    if size is not None and size != max(grid.shape):
        scale = size / max(grid.shape)
        img = cv2.resize(img, (round(grid.width * scale), round(grid.height * scale)), interpolation=cv2.INTER_NEAREST)
    shift = 4

    def poly(points: np.ndarray) -> np.ndarray:
        return np.round((np.asarray(points) + 0.5) * scale * (1 << shift)).astype(np.int32).reshape(-1, 1, 2)

    for path in population:
        cv2.polylines(img, [poly(path)], False, (150, 190, 255), 1, cv2.LINE_AA, shift)
    if best is not None:
        cv2.polylines(img, [poly(best)], False, (20, 60, 230), max(1, round(2 * scale)), cv2.LINE_AA, shift)
    radius = max(2, round(4 * scale)) << shift
    if start is not None:
        c = poly(np.asarray(start)[None])[0, 0]
        cv2.rectangle(img, tuple(c - radius), tuple(c + radius), (0, 170, 0), -1, cv2.LINE_AA, shift)
    if goal is not None:
        c = poly(np.asarray(goal)[None])[0, 0]
        cv2.circle(img, tuple(c), radius, (220, 0, 0), -1, cv2.LINE_AA, shift)
    return img


def save_path_figure(grid: GridMap, path: np.ndarray, start: Sequence[float], goal: Sequence[float],
                     out: str | os.PathLike, title: str | None = None, dpi: int = 150) -> None:
    """The paper's Fig. 9: the map, the path as a blue line, start a green square, goal a red hexagon."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 5.5 * grid.height / grid.width + 0.3))
    ax.imshow(map_rgb(grid), interpolation="nearest")
    path = np.asarray(path)
    ax.plot(path[:, 0], path[:, 1], "-", color="tab:blue", linewidth=1.8, label="path")
    ax.plot(*start, marker="s", color="tab:green", markersize=9, linestyle="none", label="start")
    ax.plot(*goal, marker="h", color="tab:red", markersize=11, linestyle="none", label="goal")
    ax.set_xlim(-0.5, grid.width - 0.5)
    ax.set_ylim(grid.height - 0.5, -0.5)
    ax.set_xlabel("x (px)")
    ax.set_ylabel("y (px)")
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    fig.tight_layout()
    fig.savefig(os.fspath(out), dpi=dpi)
    plt.close(fig)
