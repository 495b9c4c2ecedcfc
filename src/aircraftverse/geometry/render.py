"""A picture of the aircraft in four views, parts coloured by kind, with a legend and a scale bar (matplotlib)."""

from __future__ import annotations

import numpy as np

from .. import _libm as libm
from .._io import figure_bytes

from .shapes import PartMesh

#: part kind (netlist instance name prefix) → (colour, legend label)
KINDS = {"Propeller": ("#9ecae1", "propeller"), "Motor": ("#636363", "motor"), "Wing": ("#fdae6b", "wing"),
         "Fuselage": ("#bdbdbd", "fuselage"), "Battery": ("#fb6a4a", "battery"), "Cargo": ("#a1d99b", "cargo"),
         "Flange": ("#807dba", "flange")}
STRUCTURE = ("#4a4a4a", "arms, hubs, connectors")
#: the 2-D views: title, horizontal axis, vertical axis, depth axis and its sign (towards the viewer),
#: in the up-is-+z frame
VIEWS_2D = (("front (from +x)", 1, 2, 0, 1.0), ("side (from -y)", 0, 2, 1, -1.0), ("top", 0, 1, 2, 1.0))
_LIGHT = np.array([0.3, -0.4, 0.87])


def _kind(name: str) -> tuple[str, str]:
    return next((v for key, v in KINDS.items() if name.startswith(key)), STRUCTURE)


def _triangles(meshes):
    """All triangles in the up-is-+z frame (CAD z is down) with a colour per triangle and the kinds seen."""
    tris, colors, kinds = [], [], {}
    for m in meshes:
        t = m.vertices[m.faces] * np.array([1.0, 1.0, -1.0])
        color, label = _kind(m.name)
        kinds[label] = color
        tris.append(t)
        colors.append(np.repeat([_rgb(color, label)], len(t), axis=0))
    if not tris:
        return np.zeros((0, 3, 3)), np.zeros((0, 4)), kinds
    return np.concatenate(tris), np.concatenate(colors), kinds


#: kinds drawn see-through, so that what they enclose (batteries, sensors) shows
SEE_THROUGH = {"fuselage": 0.35}


def _rgb(hex_color: str, label: str = "") -> np.ndarray:
    return np.array([int(hex_color[i:i + 2], 16) / 255 for i in (1, 3, 5)] + [SEE_THROUGH.get(label, 1.0)])


def _shade(tris: np.ndarray, colors: np.ndarray) -> np.ndarray:
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    light = _LIGHT / np.linalg.norm(_LIGHT)
    shaded = colors.copy()
    shaded[:, :3] = np.clip(colors[:, :3] * (0.55 + 0.45 * np.abs(n @ light))[:, None], 0.0, 1.0)
    return shaded


def _scale_length_mm(extent_mm: float) -> float:
    """A round scale-bar length of about a fifth of the extent (1-2-5 steps)."""
    target = max(extent_mm / 5.0, 1e-9)
    base = 10.0 ** np.floor(libm.log10(target))
    return float(next(s * base for s in (5, 2, 1) if s * base <= target * 1.0001))


def _scale_label(length_mm: float) -> str:
    return f"{length_mm / 1000:g} m" if length_mm >= 1000 else f"{length_mm:g} mm"


def _draw_2d(ax, tris, colors, h, v, d, sign, title):
    from matplotlib.collections import PolyCollection

    depth = sign * tris[:, :, d].mean(axis=1)
    order = np.argsort(depth, kind="stable")
    poly = tris[order][:, :, [h, v]]
    ax.add_collection(PolyCollection(poly, facecolors=colors[order], edgecolors="none"))
    lo, hi = tris[:, :, [h, v]].reshape(-1, 2).min(axis=0), tris[:, :, [h, v]].reshape(-1, 2).max(axis=0)
    pad = 0.04 * max((hi - lo).max(), 1.0)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - 3 * pad, hi[1] + pad)
    ax.set_aspect("equal")
    bar = _scale_length_mm(hi[0] - lo[0])
    y = lo[1] - 2 * pad
    ax.plot([lo[0], lo[0] + bar], [y, y], color="k", lw=2)
    ax.text(lo[0] + bar / 2, y - 0.4 * pad, _scale_label(bar), ha="center", va="top", fontsize=9)
    ax.set_title(title, fontsize=10)
    ax.set_axis_off()


def _draw_iso(ax, tris, colors):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax.add_collection3d(Poly3DCollection(tris, facecolors=colors, edgecolors="none"))
    pts = tris.reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    ext = np.maximum(hi - lo, 1e-3 * max((hi - lo).max(), 1.0))
    for setter, a, b in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), lo, lo + ext):
        setter(a, b)
    ax.set_box_aspect(ext)
    ax.set_proj_type("ortho")
    ax.view_init(elev=25, azim=-60)
    ax.set_title("isometric", fontsize=10)
    ax.set_axis_off()


def render_image(meshes: list[PartMesh], title: str = "", fmt: str = "png", size_px: int = 1200) -> bytes:
    """Picture bytes (``png``, ``jpeg``, ``svg`` or ``pdf``) of four views: isometric, front, side, top."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    tris, colors, kinds = _triangles(meshes)
    fig = plt.figure(figsize=(size_px / 100, size_px / 100 * 0.85), dpi=100)
    if len(tris):
        shaded = _shade(tris, colors)
        _draw_iso(fig.add_subplot(2, 2, 1, projection="3d"), tris, shaded)
        for k, (label, h, v, d, sign) in enumerate(VIEWS_2D):
            _draw_2d(fig.add_subplot(2, 2, k + 2), tris, shaded, h, v, d, sign, label)
        fig.legend(handles=[Patch(color=c, label=label) for label, c in kinds.items()], loc="lower center",
                   ncol=min(len(kinds), 8), frameon=False, fontsize=9)
    else:
        fig.text(0.5, 0.5, "no parts to draw", ha="center", va="center")
    if title:
        fig.suptitle(title)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.93, bottom=0.06, wspace=0.05, hspace=0.12)
    return figure_bytes(fig, fmt, dpi=None)
