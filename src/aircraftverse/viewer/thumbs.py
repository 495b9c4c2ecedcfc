"""Row thumbnails: a design's point cloud seen from above, as a tiny SVG made of numbers only."""

from __future__ import annotations

from pathlib import Path

import numpy as np

GRID = 40  # cells per side
_BLANK = (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {GRID} {GRID}" width="{GRID}" height="{GRID}">'
          f'<rect width="{GRID}" height="{GRID}" fill="#eee"/></svg>')


def thumbnail_svg(points: np.ndarray | None) -> str:
    """Top view of ``(n, 3)`` points in the CAD frame (nose up: grammar forward is −x), or a grey square."""
    if points is None or points.ndim != 2 or points.shape[1] != 3 or not len(points):
        return _BLANK
    pts = np.asarray(points, dtype=float)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if not len(pts):
        return _BLANK
    h, v = pts[:, 1], pts[:, 0]  # horizontal: y (right), vertical: x (aft, down the picture)
    lo_h, lo_v = h.min(), v.min()
    extent = max(h.max() - lo_h, v.max() - lo_v, 1e-9)
    scale = (GRID - 3) / extent
    off_h = 1 + ((GRID - 3) - (h.max() - lo_h) * scale) / 2
    off_v = 1 + ((GRID - 3) - (v.max() - lo_v) * scale) / 2
    cells = np.unique(np.stack([(h - lo_h) * scale + off_h, (v - lo_v) * scale + off_v], axis=1).astype(int), axis=0)
    path = "".join(f"M{a} {b}h1v1h-1z" for a, b in cells.tolist())
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {GRID} {GRID}" width="{GRID}" height="{GRID}">'
            f'<path fill="#2b5d8a" d="{path}"/></svg>')


def read_points(path: Path | None) -> np.ndarray | None:
    """``pointCloud.npy`` (numbers only, never pickles), or None when absent or unreadable."""
    if path is None:
        return None
    try:
        arr = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError):
        return None
    return arr if np.issubdtype(arr.dtype, np.number) else None
