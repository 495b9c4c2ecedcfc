"""A picture of the aircraft from a few angles (matplotlib, Agg; no OpenCascade needed)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .._io import write_atomic
from .shapes import PartMesh

_COLORS = {"Propeller": "#9ecae1", "Wing": "#fdae6b", "Fuselage": "#bdbdbd", "Cargo": "#a1d99b",
           "Motor": "#636363", "Battery": "#fb6a4a", "Flange": "#807dba"}
VIEWS = (("iso", 25, -60), ("front", 0, 180), ("side", 0, -90), ("top", 90, -90))


def render_png(meshes: list[PartMesh], title: str = "", size_px: int = 1200) -> bytes:
    """PNG bytes of four views (isometric, front, side, top); CAD z is flipped so up is up."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = plt.figure(figsize=(size_px / 100, size_px / 100), dpi=100)
    allv = np.concatenate([m.vertices for m in meshes]) * np.array([1, 1, -1]) if meshes else np.zeros((1, 3))
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    c, r = (lo + hi) / 2, max((hi - lo).max() / 2, 1.0)
    for k, (label, elev, azim) in enumerate(VIEWS):
        ax = fig.add_subplot(2, 2, k + 1, projection="3d")
        for m in meshes:
            tri = m.vertices[m.faces] * np.array([1, 1, -1])
            color = next((v for key, v in _COLORS.items() if m.name.startswith(key)), "#4a4a4a")
            ax.add_collection3d(Poly3DCollection(tri, facecolor=color, edgecolor="none", alpha=0.9))
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(c[2] - r, c[2] + r)
        ax.view_init(elev=elev, azim=azim)
        ax.set_title(label)
        ax.set_axis_off()
    if title:
        fig.suptitle(title)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def write_render(meshes: list[PartMesh], path, title: str = "") -> None:
    """Write the PNG atomically."""
    write_atomic(Path(path), render_png(meshes, title))
