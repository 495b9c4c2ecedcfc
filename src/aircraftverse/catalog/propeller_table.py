"""APC "PER3" propeller performance tables: reading, bilinear (J, ω) lookup and scaling.

A :class:`PropellerTable` holds the *raw* (unscaled) thrust and power coefficients of one APC
propeller on a rectangular grid of advance ratio ``J`` [-] and shaft speed ``ω`` [rad/s], built
exactly as the SwRI flight-dynamics model's ``propread`` routine does (fdm-spec §1.5):

* every ``PROP RPM = N`` block of the PER3 file is read; J comes from columns 19–25, Ct from
  columns 40–49 and Cp from columns 51–61 (1-based, inclusive);
* a block that contains a NaN anywhere in its data rows is skipped;
* the J axis is the J column of the first (lowest-RPM) block kept; every other block is linearly
  re-interpolated onto that axis, holding its end values outside its own J range;
* the ω axis is ``2π·RPM/60``.

Lookup (:meth:`PropellerTable.ct_at`, :meth:`PropellerTable.cp_at`) is bilinear in (J, ω) with
the coordinates clamped to the grid, so values outside the grid are held constant at the edge
(the FDM's ``table`` routine). The FDM multiplies the coefficients by Ct_scale = 0.9 and
Cp_scale = 1.1 before use; that is :meth:`PropellerTable.scaled`, never done implicitly.
"""

from __future__ import annotations

import math
import os
from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, NamedTuple, Union

import numpy as np

from ..errors import CatalogError

__all__ = [
    "FDM_CP_SCALE",
    "FDM_CT_SCALE",
    "BilinearCoefficients",
    "PropellerTable",
    "TableCell",
    "read_per3",
    "read_per3_blocks",
    "table_from_blocks",
]

#: Thrust-coefficient factor the SwRI FDM applies to every PER3 table [-].
FDM_CT_SCALE = 0.9
#: Power-coefficient factor the SwRI FDM applies to every PER3 table [-].
FDM_CP_SCALE = 1.1

_RPM_TO_RAD_S = 2.0 * math.pi / 60.0

# 0-based half-open slices of the fixed PER3 columns (1-based inclusive 19-25, 40-49, 51-61).
_J_COLS = slice(18, 25)
_CT_COLS = slice(39, 49)
_CP_COLS = slice(50, 61)


class TableCell(NamedTuple):
    """The grid cell that brackets a point (J, ω), with the bilinear weights.

    The interpolated value of a coefficient array ``c`` (shape ``(nW, nJ)``) is::

        (1 - w_omega) * ((1 - w_j) * c[i_omega, i_j]     + w_j * c[i_omega, i_j + 1])
        +     w_omega * ((1 - w_j) * c[i_omega + 1, i_j] + w_j * c[i_omega + 1, i_j + 1])

    ``i_j + 1`` and ``i_omega + 1`` are always valid indices when the axis has at least two
    points (for a one-point axis both indices are 0 and the weight is 0).

    Attributes
    ----------
    i_j
        Index of the lower J node, ``0 <= i_j <= nJ - 2`` [-].
    i_omega
        Index of the lower ω node, ``0 <= i_omega <= nW - 2`` [-].
    w_j
        Weight of the upper J node, in [0, 1] [-].
    w_omega
        Weight of the upper ω node, in [0, 1] [-].
    j_clamped
        True when J lay outside the J axis and was clamped to its edge (the value then does
        not depend on J).
    omega_clamped
        True when ω lay outside the ω axis and was clamped to its edge.
    """

    i_j: int
    i_omega: int
    w_j: float
    w_omega: float
    j_clamped: bool
    omega_clamped: bool


class BilinearCoefficients(NamedTuple):
    """The bilinear patch ``c(J, ω) = a + b·J + c·ω + d·J·ω`` that the table equals locally.

    Valid for (J, ω) inside the cell it was computed for (see :meth:`PropellerTable.cell`); on a
    clamped side the dependence on that coordinate vanishes (``b = d = 0`` when J is clamped,
    ``c = d = 0`` when ω is clamped). This is what the FDM's Newton iteration substitutes into the
    motor torque balance (fdm-spec §1.6).

    Attributes
    ----------
    a
        Constant term [-].
    b
        Coefficient of J [-].
    c
        Coefficient of ω [s/rad].
    d
        Coefficient of J·ω [s/rad].
    """

    a: float
    b: float
    c: float
    d: float


def _locate(axis: list, x: float) -> tuple[int, float, bool]:
    """Return (lower index, upper weight, clamped) of ``x`` on a strictly increasing ``axis``."""
    n = len(axis)
    if n == 1:
        return 0, 0.0, x != axis[0]
    if x <= axis[0]:
        return 0, 0.0, x < axis[0]
    if x >= axis[-1]:
        return n - 2, 1.0, x > axis[-1]
    i = bisect_right(axis, x) - 1
    x0 = axis[i]
    return i, (x - x0) / (axis[i + 1] - x0), False


def _readonly(a, shape_name: str, ndim: int) -> np.ndarray:
    """Return ``a`` as a read-only C-contiguous float64 array with ``ndim`` dimensions."""
    arr = np.array(a, dtype=np.float64, order="C", copy=True)
    if arr.ndim != ndim:
        raise ValueError(f"{shape_name} must be {ndim}-D, got shape {arr.shape!r}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class PropellerTable:
    """Thrust and power coefficients of one propeller on a (J, ω) grid, with bilinear lookup.

    Parameters
    ----------
    j
        (nJ,) float64, strictly increasing advance-ratio axis ``J = V/(n·D)`` [-].
    omega_rad_s
        (nW,) float64, strictly increasing shaft-speed axis [rad/s].
    ct
        (nW, nJ) float64 thrust coefficient ``Ct = T/(ρ·n²·D⁴)`` [-]; row ``k`` belongs to
        ``omega_rad_s[k]``.
    cp
        (nW, nJ) float64 power coefficient ``Cp = P/(ρ·n³·D⁵)`` [-].

    Notes
    -----
    The arrays are copied and made read-only. Tables read by :func:`read_per3` are raw APC
    numbers; the SwRI FDM uses ``table.scaled(FDM_CT_SCALE, FDM_CP_SCALE)``.

    Examples
    --------
    >>> t = PropellerTable(j=[0.0, 1.0], omega_rad_s=[100.0, 200.0],
    ...                    ct=[[0.1, 0.0], [0.2, 0.1]], cp=[[0.05, 0.03], [0.06, 0.04]])
    >>> round(t.ct_at(0.5, 150.0), 12)
    0.1
    >>> t.ct_at(-1.0, 50.0)  # clamped to the (J=0, ω=100) corner
    0.1
    """

    j: np.ndarray
    omega_rad_s: np.ndarray
    ct: np.ndarray
    cp: np.ndarray
    # plain-Python copies for the fast scalar path (not part of the value)
    _j_list: list = field(init=False, repr=False, compare=False)
    _w_list: list = field(init=False, repr=False, compare=False)
    _ct_rows: list = field(init=False, repr=False, compare=False)
    _cp_rows: list = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        j = _readonly(self.j, "j", 1)
        w = _readonly(self.omega_rad_s, "omega_rad_s", 1)
        ct = _readonly(self.ct, "ct", 2)
        cp = _readonly(self.cp, "cp", 2)
        if j.size == 0 or w.size == 0:
            raise ValueError(f"empty propeller table axes: j {j.shape!r}, omega {w.shape!r}")
        for name, arr in (("ct", ct), ("cp", cp)):
            if arr.shape != (w.size, j.size):
                raise ValueError(
                    f"{name} must have shape (len(omega_rad_s), len(j)) = {(w.size, j.size)!r}, "
                    f"got {arr.shape!r}"
                )
        for name, axis in (("j", j), ("omega_rad_s", w)):
            if axis.size > 1 and not np.all(np.diff(axis) > 0):
                raise ValueError(f"{name} must be strictly increasing, got {axis!r}")
        setter = object.__setattr__
        setter(self, "j", j)
        setter(self, "omega_rad_s", w)
        setter(self, "ct", ct)
        setter(self, "cp", cp)
        setter(self, "_j_list", j.tolist())
        setter(self, "_w_list", w.tolist())
        setter(self, "_ct_rows", ct.tolist())
        setter(self, "_cp_rows", cp.tolist())

    # ------------------------------------------------------------------ identity
    def __eq__(self, other):
        if not isinstance(other, PropellerTable):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, n), getattr(other, n))
            for n in ("j", "omega_rad_s", "ct", "cp")
        )

    def __hash__(self):
        return hash(tuple(getattr(self, n).tobytes() for n in ("j", "omega_rad_s", "ct", "cp")))

    @property
    def shape(self) -> tuple[int, int]:
        """``(nW, nJ)``: number of ω rows and J columns [-]."""
        return self.ct.shape

    @property
    def rpm(self) -> np.ndarray:
        """(nW,) float64 ω axis expressed in revolutions per minute [rpm]."""
        return self.omega_rad_s / _RPM_TO_RAD_S

    # ------------------------------------------------------------------ lookup
    def ct_at(self, j, omega_rad_s):
        """Thrust coefficient at (J, ω), bilinear with clamping at the grid edges.

        Parameters
        ----------
        j
            float or array, advance ratio [-].
        omega_rad_s
            float or array (broadcast against ``j``), shaft speed [rad/s].

        Returns
        -------
        float or ndarray
            Raw Ct [-]; a Python float when both inputs are scalars, otherwise an array of the
            broadcast shape.
        """
        if isinstance(j, (float, int)) and isinstance(omega_rad_s, (float, int)):
            return self._scalar(self._ct_rows, j, omega_rad_s)
        return self._vector(self.ct, j, omega_rad_s)

    def cp_at(self, j, omega_rad_s):
        """Power coefficient at (J, ω), bilinear with clamping at the grid edges.

        Parameters
        ----------
        j
            float or array, advance ratio [-].
        omega_rad_s
            float or array (broadcast against ``j``), shaft speed [rad/s].

        Returns
        -------
        float or ndarray
            Raw Cp [-]; a Python float when both inputs are scalars, otherwise an array of the
            broadcast shape.
        """
        if isinstance(j, (float, int)) and isinstance(omega_rad_s, (float, int)):
            return self._scalar(self._cp_rows, j, omega_rad_s)
        return self._vector(self.cp, j, omega_rad_s)

    def cell(self, j: float, omega_rad_s: float) -> TableCell:
        """Return the grid cell bracketing (J, ω) and its bilinear weights.

        Parameters
        ----------
        j
            Advance ratio [-].
        omega_rad_s
            Shaft speed [rad/s].

        Returns
        -------
        TableCell
            Lower indices ``i_j``, ``i_omega``, upper-node weights ``w_j``, ``w_omega`` in [0, 1]
            and the clamping flags; see :class:`TableCell` for the interpolation formula.
        """
        ij, wj, cj = _locate(self._j_list, float(j))
        iw, ww, cw = _locate(self._w_list, float(omega_rad_s))
        return TableCell(ij, iw, wj, ww, cj, cw)

    def bilinear_coefficients(
        self, j: float, omega_rad_s: float, which: Literal["cp", "ct"] = "cp"
    ) -> BilinearCoefficients:
        """Return ``(a, b, c, d)`` with ``coef(J, ω) = a + b·J + c·ω + d·J·ω`` on the cell of (J, ω).

        Substituting ``J = 2π·V_ax/(ω·D)`` into this patch turns the FDM's motor torque balance
        into a cubic in ω (fdm-spec §1.6). On a clamped side the patch is constant in that
        coordinate, so it reproduces :meth:`cp_at` / :meth:`ct_at` exactly at (J, ω).

        Parameters
        ----------
        j
            Advance ratio selecting the cell [-].
        omega_rad_s
            Shaft speed selecting the cell [rad/s].
        which
            ``"cp"`` (default) or ``"ct"``: the coefficient table to use.

        Returns
        -------
        BilinearCoefficients
            ``a`` [-], ``b`` [-], ``c`` [s/rad], ``d`` [s/rad].
        """
        if which == "cp":
            rows = self._cp_rows
        elif which == "ct":
            rows = self._ct_rows
        else:
            raise ValueError(f"which must be 'cp' or 'ct', got {which!r}")
        cell = self.cell(j, omega_rad_s)
        # weights of the (lower, upper) node as affine functions p + q*x of each coordinate
        pj, qj = self._affine_weights(self._j_list, cell.i_j, cell.w_j, cell.j_clamped)
        pw, qw = self._affine_weights(self._w_list, cell.i_omega, cell.w_omega, cell.omega_clamped)
        a = b = c = d = 0.0
        nj = len(self._j_list)
        nw = len(self._w_list)
        for m in (0, 1):
            row = rows[min(cell.i_omega + m, nw - 1)]
            for k in (0, 1):
                v = row[min(cell.i_j + k, nj - 1)]
                a += pj[k] * pw[m] * v
                b += qj[k] * pw[m] * v
                c += pj[k] * qw[m] * v
                d += qj[k] * qw[m] * v
        return BilinearCoefficients(a, b, c, d)

    @staticmethod
    def _affine_weights(axis: list, i: int, w: float, clamped: bool):
        """Lower/upper node weights of a 1-D cell written as ``p + q·x`` (q = 0 when clamped)."""
        if len(axis) == 1 or clamped:
            return (1.0 - w, w), (0.0, 0.0)
        x0, x1 = axis[i], axis[i + 1]
        h = x1 - x0
        return (x1 / h, -x0 / h), (-1.0 / h, 1.0 / h)

    def _scalar(self, rows: list, j: float, w: float) -> float:
        """Bilinear lookup for two Python scalars (bisect on lists; about a microsecond)."""
        ja = self._j_list
        wa = self._w_list
        nj = len(ja)
        nw = len(wa)
        # J
        if nj == 1:
            ij, tj = 0, 0.0
        elif j <= ja[0]:
            ij, tj = 0, 0.0
        elif j >= ja[-1]:
            ij, tj = nj - 2, 1.0
        else:
            ij = bisect_right(ja, j) - 1
            tj = (j - ja[ij]) / (ja[ij + 1] - ja[ij])
        # omega
        if nw == 1:
            r = rows[0]
            return r[ij] if nj == 1 else r[ij] + tj * (r[ij + 1] - r[ij])
        if w <= wa[0]:
            iw, tw = 0, 0.0
        elif w >= wa[-1]:
            iw, tw = nw - 2, 1.0
        else:
            iw = bisect_right(wa, w) - 1
            tw = (w - wa[iw]) / (wa[iw + 1] - wa[iw])
        r0 = rows[iw]
        r1 = rows[iw + 1]
        if nj == 1:
            v0 = r0[0]
            v1 = r1[0]
        else:
            v0 = r0[ij] + tj * (r0[ij + 1] - r0[ij])
            v1 = r1[ij] + tj * (r1[ij + 1] - r1[ij])
        return v0 + tw * (v1 - v0)

    def _vector(self, c: np.ndarray, j, w):
        """Bilinear lookup on broadcast numpy arrays."""
        jj, ww = np.broadcast_arrays(np.asarray(j, dtype=np.float64), np.asarray(w, dtype=np.float64))
        ij, tj = self._locate_array(self.j, jj)
        iw, tw = self._locate_array(self.omega_rad_s, ww)
        ij1 = np.minimum(ij + 1, self.j.size - 1)
        iw1 = np.minimum(iw + 1, self.omega_rad_s.size - 1)
        v0 = c[iw, ij] + tj * (c[iw, ij1] - c[iw, ij])
        v1 = c[iw1, ij] + tj * (c[iw1, ij1] - c[iw1, ij])
        out = v0 + tw * (v1 - v0)
        if out.ndim == 0 and np.ndim(j) == 0 and np.ndim(w) == 0:
            return float(out)
        return out

    @staticmethod
    def _locate_array(axis: np.ndarray, x: np.ndarray):
        """Vectorised :func:`_locate` without the clamping flags."""
        n = axis.size
        if n == 1:
            return np.zeros(x.shape, dtype=np.intp), np.zeros(x.shape)
        xc = np.clip(x, axis[0], axis[-1])
        i = np.clip(np.searchsorted(axis, xc, side="right") - 1, 0, n - 2)
        x0 = axis[i]
        t = (xc - x0) / (axis[i + 1] - x0)
        return i, t

    # ------------------------------------------------------------------ copies
    def scaled(self, ct_scale: float, cp_scale: float) -> "PropellerTable":
        """Return a copy with ``ct`` multiplied by ``ct_scale`` and ``cp`` by ``cp_scale``.

        Parameters
        ----------
        ct_scale
            Factor on the thrust coefficient [-] (the FDM uses :data:`FDM_CT_SCALE` = 0.9).
        cp_scale
            Factor on the power coefficient [-] (the FDM uses :data:`FDM_CP_SCALE` = 1.1).

        Returns
        -------
        PropellerTable
            New table on the same axes.
        """
        return PropellerTable(
            j=self.j,
            omega_rad_s=self.omega_rad_s,
            ct=self.ct * float(ct_scale),
            cp=self.cp * float(cp_scale),
        )


# ---------------------------------------------------------------------- PER3 reader

PathOrText = Union[str, os.PathLike]


def _is_data_row(line: str) -> bool:
    """True for a numeric table row of a PER3 block (first field is the speed V in mph)."""
    parts = line.split(None, 1)
    if len(parts) < 2:
        return False
    try:
        float(parts[0])
    except ValueError:
        return False
    return True


def _parse_row(line: str, columns: str) -> tuple[float, float, float]:
    """Return (J, Ct, Cp) of one data row, from the fixed columns or by whitespace split."""
    if columns == "fixed":
        try:
            return float(line[_J_COLS]), float(line[_CT_COLS]), float(line[_CP_COLS])
        except ValueError:
            pass  # fall back to the whitespace split below
    fields = line.split()
    return float(fields[1]), float(fields[3]), float(fields[4])


def _parse_blocks(text: str, columns: str) -> list[tuple[float, list[tuple[float, float, float]]]]:
    """Split a PER3 text into (rpm, rows) blocks, dropping blocks with a NaN or no rows."""
    blocks: list[tuple[float, list, bool]] = []
    current = None
    for line in text.splitlines():
        if "PROP RPM" in line:
            try:
                rpm = float(line.split("=", 1)[1].split()[0])
            except (IndexError, ValueError) as err:
                raise CatalogError(f"cannot read the RPM of block header {line.strip()!r}") from err
            current = [rpm, [], False]
            blocks.append(current)
            continue
        if current is None or not _is_data_row(line):
            continue
        if "nan" in line.lower():
            current[2] = True
            continue
        try:
            current[1].append(_parse_row(line, columns))
        except (IndexError, ValueError):
            current[2] = True  # an unreadable number poisons the block like a NaN
    return [(rpm, rows) for rpm, rows, bad in blocks if rows and not bad]


def _read_text(path_or_text: PathOrText) -> tuple[str, str | None]:
    """Return (text, file name or None) of a PER3 path or text."""
    if isinstance(path_or_text, os.PathLike) or (
        isinstance(path_or_text, str) and "\n" not in path_or_text
    ):
        source = str(path_or_text)
        try:
            return Path(path_or_text).read_text(encoding="latin-1"), source
        except OSError as err:
            raise CatalogError(f"cannot read PER3 file: {err.strerror or err}", file=source) from err
    return str(path_or_text), None


def read_per3_blocks(
    path_or_text: PathOrText, *, columns: Literal["fixed", "whitespace"] = "fixed"
) -> list[tuple[float, np.ndarray]]:
    """Read the valid RPM blocks of an APC PER3 file, without re-gridding them.

    Parameters
    ----------
    path_or_text
        A path (``str`` without a newline, or ``os.PathLike``) or the file's text (a ``str``
        containing a newline).
    columns
        ``"fixed"`` or ``"whitespace"``; see :func:`read_per3`.

    Returns
    -------
    list of (float, ndarray)
        ``(rpm, rows)`` sorted by RPM [rpm], where ``rows`` is an (n, 3) float64 array of
        J [-], Ct [-], Cp [-] in file order. Blocks with a NaN or without rows are left out.

    Raises
    ------
    CatalogError
        If the file cannot be read, a block header has no RPM, or no block is valid.
    """
    if columns not in ("fixed", "whitespace"):
        raise ValueError(f"columns must be 'fixed' or 'whitespace', got {columns!r}")
    text, source = _read_text(path_or_text)
    try:
        blocks = _parse_blocks(text, columns)
        if not blocks:
            raise CatalogError("no valid 'PROP RPM =' block (every block empty or containing NaN)")
    except CatalogError as err:
        raise err.with_file(source) if source else err
    blocks.sort(key=lambda b: b[0])
    return [(rpm, np.array(rows, dtype=np.float64).reshape(-1, 3)) for rpm, rows in blocks]


def table_from_blocks(blocks) -> PropellerTable:
    """Build the rectangular (J, ω) table from PER3 RPM blocks, as the FDM's ``propread`` does.

    Parameters
    ----------
    blocks
        Sequence of ``(rpm, rows)``: ``rpm`` [rpm] and ``rows`` an (n, 3) array of J [-],
        Ct [-], Cp [-] (e.g. from :func:`read_per3_blocks`). Sorted by RPM here.

    Returns
    -------
    PropellerTable
        J axis = J column of the lowest-RPM block; every other block linearly re-interpolated
        onto it with its end values held outside its own J range; ω = 2π·RPM/60 [rad/s].

    Raises
    ------
    CatalogError
        If there is no block, two blocks share an RPM, or the first J column is not strictly
        increasing.
    """
    blocks = sorted(((float(rpm), np.asarray(rows, dtype=np.float64)) for rpm, rows in blocks),
                    key=lambda b: b[0])
    if not blocks:
        raise CatalogError("no PER3 RPM block to tabulate")
    rpms = [b[0] for b in blocks]
    if len(set(rpms)) != len(rpms):
        raise CatalogError(f"duplicate RPM blocks in PER3 data: {rpms!r}")
    first = blocks[0][1]
    j_axis = first[:, 0]
    if j_axis.size > 1 and not np.all(np.diff(j_axis) > 0):
        raise CatalogError("J column of the first RPM block is not strictly increasing")
    ct = np.empty((len(blocks), j_axis.size))
    cp = np.empty_like(ct)
    ct[0], cp[0] = first[:, 1], first[:, 2]
    for k in range(1, len(blocks)):
        arr = blocks[k][1]
        order = np.argsort(arr[:, 0], kind="stable")
        jb = arr[order, 0]
        ct[k] = np.interp(j_axis, jb, arr[order, 1])  # np.interp holds the end values
        cp[k] = np.interp(j_axis, jb, arr[order, 2])
    omega = np.array(rpms, dtype=np.float64) * _RPM_TO_RAD_S
    return PropellerTable(j=j_axis, omega_rad_s=omega, ct=ct, cp=cp)


def read_per3(
    path_or_text: PathOrText, *, columns: Literal["fixed", "whitespace"] = "fixed"
) -> PropellerTable:
    """Read an APC PER3 performance file into a raw :class:`PropellerTable` (fdm-spec §1.5).

    Parameters
    ----------
    path_or_text
        A path (``str`` without a newline, or ``os.PathLike``) to a ``PER3_*.dat`` file, or the
        file's text itself (any ``str`` containing a newline).
    columns
        ``"fixed"`` (default, as the FDM does): J, Ct, Cp from the 1-based columns 19–25, 40–49,
        51–61, falling back to the whitespace-separated fields 2, 4, 5 of a row whose fixed
        columns do not parse. ``"whitespace"``: always split on whitespace. Both give identical
        tables on all 348 AircraftVerse files.

    Returns
    -------
    PropellerTable
        Unscaled Ct, Cp on the J axis of the lowest-RPM valid block [-] and ω = 2π·RPM/60
        [rad/s].

    Raises
    ------
    CatalogError
        If the file cannot be read or holds no valid (NaN-free, non-empty) RPM block.

    See Also
    --------
    read_per3_blocks, table_from_blocks : the two steps of this function.
    """
    blocks = read_per3_blocks(path_or_text, columns=columns)
    is_text = isinstance(path_or_text, str) and "\n" in path_or_text
    source = None if is_text else str(path_or_text)
    try:
        return table_from_blocks(blocks)
    except CatalogError as err:
        raise err.with_file(source) if source else err
