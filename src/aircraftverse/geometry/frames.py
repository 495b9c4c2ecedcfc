"""Rigid frames and rotations in the AircraftVerse CAD frame (mm, z down).

A :class:`Frame` is what a STEP ``AXIS2_PLACEMENT_3D`` holds: an origin and two unit axes (local z and
local x); local y = z × x. ``Frame.matrix`` is the 3×3 matrix whose columns are the local x, y, z axes, so a
point ``p_local`` maps to ``origin + matrix @ p_local``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._linalg import dot, matmul, unit

UP = np.array([0.0, 0.0, -1.0])
"""Physical up in the CAD frame (z points down)."""


def cross3(a, b) -> np.ndarray:
    """a × b of two 3-vectors: np.cross's own arithmetic (the same bits) without its overhead on one pair."""
    (a0, a1, a2), (b0, b1, b2) = np.asarray(a, dtype=float).tolist(), np.asarray(b, dtype=float).tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def rot(axis, angle_deg: float) -> np.ndarray:
    """Right-handed rotation matrix by ``angle_deg`` [deg] about the unit vector ``axis`` (Rodrigues)."""
    k = unit(axis)
    t = math.radians(angle_deg)
    c, s = math.cos(t), math.sin(t)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return c * np.eye(3) + s * kx + (1.0 - c) * np.outer(k, k)


@dataclass(frozen=True, eq=False)
class Frame:
    """A placement: ``origin`` (3,) [mm], local ``z`` and ``x`` axes (3,) unit vectors, orthogonal."""

    origin: np.ndarray
    z: np.ndarray
    x: np.ndarray

    @classmethod
    def make(cls, origin, z, x) -> "Frame":
        """Build a frame, re-orthonormalising ``x`` against ``z``."""
        z = unit(z)
        x = np.asarray(x, dtype=float)
        x = unit(x - dot(x, z) * z)
        return cls(np.asarray(origin, dtype=float).copy(), z, x)

    @classmethod
    def identity(cls) -> "Frame":
        """The CAD frame itself."""
        return cls(np.zeros(3), np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))

    @cached_property
    def y(self) -> np.ndarray:
        """Local y axis = z × x (read-only)."""
        y = cross3(self.z, self.x)
        y.setflags(write=False)
        return y

    @cached_property
    def matrix(self) -> np.ndarray:
        """(3, 3) float: columns are the local x, y, z axes in CAD coordinates (read-only)."""
        m = np.column_stack([self.x, self.y, self.z])
        m.setflags(write=False)
        return m

    def to_global(self, pts) -> np.ndarray:
        """Map local points (n, 3) [mm] to CAD coordinates."""
        return matmul(pts, self.matrix.T) + self.origin

    def homogeneous(self) -> np.ndarray:
        """(4, 4) float transform local → CAD."""
        m = np.eye(4)
        m[:3, :3] = self.matrix
        m[:3, 3] = self.origin
        return m
