"""Reader for SwRI FDM namelist input files (``&aircraft_data ... /``) and the model built from them.

The SwRI ``new_fdm`` program reads one Fortran namelist with derived-type members:
``aircraft%mass = 6.04``, ``propeller(3)%x = 155.6``, ``wing(1)%a = 0.101``, ``battery(1)%voltage``,
``control%...``. :func:`parse_namelist` turns the text into plain nested dicts (a reader in the house
sense: no physics); :func:`model_from_namelist` converts those dicts (mm, kg·mm², degrees) into an
SI :class:`~aircraftverse.physics.model.AircraftModel` (fdm-spec §1.1).
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Callable, Optional

from ..errors import PhysicsError
from .constants import DEFAULT_SETTINGS, DEG, FDMSettings
from .model import AircraftModel, Battery, Motor, Propeller, Wing, inertia_tensor

__all__ = ["parse_namelist", "model_from_namelist", "model_from_namelist_file", "default_table_loader",
           "find_per3_file"]

_ASSIGN = re.compile(
    r"(?P<key>[A-Za-z]\w*(?:\s*\(\s*(?P<index>[+-]?\d+)\s*\))?(?:\s*%\s*(?P<member>\w+))?)\s*=\s*"
    r"(?P<value>'[^']*'|\"[^\"]*\"|[^\s,/!'\"]+)"
)
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")


def _strip_comment(line: str) -> str:
    """Remove a ``!`` comment that is not inside quotes."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "!":
            return line[:i]
    return line


def _convert(raw: str, file, where: str):
    if raw[0] in "'\"":
        return raw[1:-1]
    low = raw.lower()
    if low in (".true.", "t", ".t."):
        return True
    if low in (".false.", "f", ".f."):
        return False
    if _NUMBER.match(raw):
        text = raw.replace("d", "e").replace("D", "e")
        if re.fullmatch(r"[+-]?\d+", text):
            return int(text)
        return float(text)
    raise PhysicsError(f"cannot read the value {raw!r}: expected a number, a quoted string or .true./.false.",
                       file=file, path=where)


def parse_namelist(text: str, *, file: Optional[str] = None) -> dict:
    """Parse an SwRI ``&aircraft_data`` namelist into nested dicts.

    Parameters
    ----------
    text
        The file's text.
    file
        File name for error messages.

    Returns
    -------
    dict
        ``{"group": "aircraft_data", "aircraft": {...}, "propeller": {1: {...}, 2: {...}},
        "wing": {...}, "battery": {...}, "control": {...}, "lines": {key: line}}`` with lower-case
        member names; values are ``int``, ``float``, ``str`` or ``bool`` as written. ``lines`` maps
        ``"propeller(3)%x"`` to its 1-based line number.

    Raises
    ------
    PhysicsError
        No ``&group`` header, a line that is not an assignment, a bad value, or a duplicate key.
    """
    out: dict = {"group": None, "lines": {}}
    in_group = False
    ended = False
    for lineno, raw_line in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw_line).strip()
        if not line:
            continue
        if not in_group:
            m = re.match(r"^[&$](\w+)\s*(.*)$", line)
            if not m:
                raise PhysicsError(f"expected the namelist header '&aircraft_data', found {ascii(line[:40])}",
                                   file=file, path=f"line {lineno}")
            out["group"] = m.group(1).lower()
            in_group = True
            line = m.group(2).strip()
            if not line:
                continue
        if ended:
            raise PhysicsError(f"text after the end '/' of the namelist: {line[:40]!r}", file=file,
                               path=f"line {lineno}")
        pos = 0
        while pos < len(line):
            while pos < len(line) and line[pos] in " \t,":
                pos += 1
            if pos >= len(line):
                break
            if line[pos] in "/&$":
                rest = line[pos + 1 :].strip().lower()
                if line[pos] == "/" or rest in ("", "end"):
                    ended = True
                    pos = len(line)
                    break
            m = _ASSIGN.match(line, pos)
            if not m:
                raise PhysicsError(
                    f"expected 'name = value' (e.g. propeller(1)%x = 155.6), found {line[pos:pos + 40]!r}",
                    file=file,
                    path=f"line {lineno}",
                )
            key_text = re.sub(r"\s+", "", m.group("key")).lower()
            where = f"line {lineno}: {key_text}"
            value = _convert(m.group("value"), file, where)
            base = re.match(r"[a-z]\w*", key_text).group(0)
            index = m.group("index")
            member = (m.group("member") or "").lower()
            if key_text in out["lines"]:
                raise PhysicsError(f"duplicate assignment (first on line {out['lines'][key_text]})", file=file,
                                   path=where)
            out["lines"][key_text] = lineno
            if index is not None:
                table = out.setdefault(base, {})
                if not isinstance(table, dict):
                    raise PhysicsError("mixes indexed and plain use of the same name", file=file, path=where)
                entry = table.setdefault(int(index), {})
                entry[member or "_value"] = value
            elif member:
                out.setdefault(base, {})[member] = value
            else:
                out[base] = value
            pos = m.end()
    if out["group"] is None:
        raise PhysicsError("empty file: expected an '&aircraft_data' namelist", file=file)
    if not ended:
        raise PhysicsError("the namelist does not end with '/'", file=file, path="end of file")
    return out


# ---------------------------------------------------------------------- tables


def find_per3_file(name: str, *, search_dirs=()) -> Optional[Path]:
    """Find a PER3 table by its basename (the namelist's relative ``prop_fname`` is not followed).

    Looks in ``search_dirs``, then in ``$AIRCRAFTVERSE_PER3_DIR``. (Library code knows no other
    folder: a caller with the APC tables elsewhere passes that folder.)

    Returns
    -------
    Path or None
        The file, or None if it is in none of those folders.
    """
    base = os.path.basename(name.replace("\\", "/"))
    dirs = [Path(d) for d in search_dirs]
    env = os.environ.get("AIRCRAFTVERSE_PER3_DIR")
    if env:
        dirs.append(Path(env))
    for d in dirs:
        candidate = d / base
        if candidate.is_file():
            return candidate
    return None


def default_table_loader(search_dirs=()) -> Callable[[str], object]:
    """Return a cached ``name -> PropellerTable`` loader that resolves names by basename.

    The table is taken from the catalog (``Catalog.load()``) when one of its propellers uses that
    PER3 file, otherwise read with :func:`aircraftverse.catalog.read_per3` from the first of
    ``search_dirs`` and ``$AIRCRAFTVERSE_PER3_DIR`` that has it (:func:`find_per3_file`).
    """
    from ..catalog import read_per3

    cache: dict = {}

    def load(name: str):
        base = os.path.basename(name.replace("\\", "/"))
        if base in cache:
            return cache[base]
        table = _table_from_catalog(base)
        if table is None:
            path = find_per3_file(base, search_dirs=search_dirs)
            if path is None:
                raise PhysicsError(
                    f"propeller table {base!r} is not in the catalog nor in {[str(d) for d in search_dirs]!r}; "
                    "put the APC PER3 file next to the namelist or set AIRCRAFTVERSE_PER3_DIR to its folder"
                )
            table = read_per3(path)
        cache[base] = table
        return table

    return load


def _table_from_catalog(base: str):
    """The catalog's table for PER3 file ``base``, or None when no catalog propeller has that file."""
    from ..catalog import Catalog

    for prop in Catalog.load().propellers.values():
        if os.path.basename(prop.performance_file) == base and prop.table_source is not None:
            return prop.table
    return None


# ---------------------------------------------------------------------- model


def _get(entry: dict, key: str, file, where: str, kind=float, default=None):
    if key not in entry:
        if default is not None:
            return default
        raise PhysicsError(f"missing {key!r}", file=file, path=where)
    value = entry[key]
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise PhysicsError(f"{key} must be a number, got {value!r}", file=file, path=where)
        return float(value)
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise PhysicsError(f"{key} must be an integer, got {value!r}", file=file, path=where)
        return value
    if not isinstance(value, str):
        raise PhysicsError(f"{key} must be a quoted string, got {value!r}", file=file, path=where)
    return value


def _indexed(nl: dict, name: str, count: int, file) -> list:
    table = nl.get(name, {})
    if not isinstance(table, dict):
        table = {}
    missing = [i for i in range(1, count + 1) if i not in table]
    if missing:
        raise PhysicsError(f"aircraft declares {count} {name}s but {name}({missing[0]}) has no fields", file=file,
                           path=f"{name}({missing[0]})")
    extra = sorted(i for i in table if i < 1 or i > count)
    if extra:
        raise PhysicsError(f"{name}({extra[0]}) is outside 1..{count} (num_{name}s = {count})", file=file,
                           path=f"{name}({extra[0]})")
    return [table[i] for i in range(1, count + 1)]


def _batteries(nl: dict, n_batt: int, file) -> list:
    batteries = []
    for i, b in enumerate(_indexed(nl, "battery", n_batt, file), start=1):
        where = f"battery({i})"
        try:
            batteries.append(
                Battery(
                    name=f"battery_{i}",
                    voltage_V=_get(b, "voltage", file, where + "%voltage"),
                    capacity_mAh=_get(b, "capacity", file, where + "%capacity"),
                    cont_discharge_rate_C=_get(b, "c_continuous", file, where + "%C_Continuous"),
                    peak_discharge_rate_C=_get(b, "c_peak", file, where + "%C_Peak", default=0.0),
                )
            )
        except ValueError as err:
            raise PhysicsError(str(err), file=file, path=where) from None
    return batteries


def _propeller(p: dict, i: int, n_batt: int, ls: float, iscale: float, loader, file) -> tuple:
    """The :class:`Propeller` of ``propeller(i)`` and its ``efficiency_ESC`` (or None)."""
    where = f"propeller({i})"

    def g(key, kind=float, default=None):
        return _get(p, key, file, f"{where}%{key}", kind=kind, default=default)

    fname = g("prop_fname", kind=str)
    try:
        table = loader(fname)
    except PhysicsError as err:
        raise PhysicsError(err.message, file=file, path=f"{where}%prop_fname") from None
    channel = g("icontrol", kind=int)
    battery = g("ibattery", kind=int, default=1)
    if channel < 1:
        raise PhysicsError(f"icontrol must be a channel number >= 1, got {channel}", file=file,
                           path=f"{where}%icontrol")
    if not 1 <= battery <= n_batt:
        raise PhysicsError(f"ibattery must be in 1..{n_batt}, got {battery}", file=file, path=f"{where}%ibattery")
    eta = g("efficiency_esc") if "efficiency_esc" in p else None
    try:
        motor = Motor(
            name=os.path.basename(str(p.get("motor_fname", ""))) or f"motor_{i}",
            kv_rpm_per_V=g("kv"),
            kt_Nm_per_A=g("kt"),
            resistance_ohm=g("rw"),
            idle_current_A=g("i_idle"),
            max_current_A=g("i_max"),
            max_power_W=g("maxpower"),
        )
        spin = g("spin", kind=int)
        prop = Propeller(
            name=str(p.get("cname", f"prop_{i}")),
            position_m=[g("x") * ls, g("y") * ls, g("z") * ls],
            axis=[g("nx"), g("ny"), g("nz")],
            spin=spin,
            diameter_m=2.0 * g("radius") * ls,
            table=table,
            motor=motor,
            channel=channel - 1,
            battery=battery - 1,
            rotor_inertia_kg_m2=g("ir", default=0.0) * iscale,
            table_name=os.path.basename(fname.replace("\\", "/")),
        )
    except ValueError as err:
        raise PhysicsError(str(err), file=file, path=where) from None
    return prop, eta


def _wing(w: dict, i: int, ls: float, settings: FDMSettings, file) -> Wing:
    where = f"wing({i})"

    def h(key, kind=float, default=None):
        return _get(w, key, file, f"{where}%{key}", kind=kind, default=default)

    ch1 = h("icontrol1", kind=int, default=0)
    ch2 = h("icontrol2", kind=int, default=0)
    try:
        return Wing(
            name=f"wing_{i}",
            position_m=[h("x") * ls, h("y") * ls, h("z") * ls],
            normal=[h("nx", default=0.0), h("ny", default=0.0), h("nz", default=0.0)],
            area_m2=h("surface_area") * ls * ls,
            lift_slope_per_rad=h("a") / DEG,
            cl0=h("c_l0", default=0.0),
            cl_max=h("c_lmax"),
            cl_min=h("c_lmin"),
            cd0=h("c_d0"),
            k=h("k"),
            max_load_N=h("max_load"),
            channel=ch1 - 1 if ch1 > 0 else None,
            bias1=h("bias1", default=1.0),
            channel2=ch2 - 1 if ch2 > 0 else None,
            bias2=h("bias2", default=0.5),
            cd_flat_plate=h("c_dfp", default=settings.wing_cd_flat_plate),
        )
    except ValueError as err:
        raise PhysicsError(str(err), file=file, path=where) from None


def model_from_namelist(nl: dict, *, file=None, table_loader=None,
                        settings: FDMSettings = DEFAULT_SETTINGS) -> AircraftModel:
    """Convert a parsed namelist (see :func:`parse_namelist`) into an :class:`AircraftModel`.

    Units of the namelist: lengths in mm (``aircraft%length_scale``, default 0.001 m/mm), masses
    in kg (``mass_scale`` 1), inertias in kg·mm², areas in mm², the wing lift slope per degree,
    resistance in Ω, KV in rpm/V.

    Parameters
    ----------
    nl
        The dicts of :func:`parse_namelist`.
    file
        The namelist's file name, for error messages; its folder is searched for PER3 tables
        that are not in the catalog (with the default ``table_loader``).
    table_loader
        Callable ``prop_fname -> PropellerTable`` (default :func:`default_table_loader`).
    settings
        Constants and tolerances.

    Raises
    ------
    PhysicsError
        A missing or ill-typed field, a propeller or wing with an impossible value, or a table
        that cannot be loaded; the message names the file and the member.
    """
    ac = nl.get("aircraft")
    if not isinstance(ac, dict):
        raise PhysicsError("no 'aircraft%...' fields", file=file)
    ls = _get(ac, "length_scale", file, "aircraft%length_scale", default=1e-3)
    ms = _get(ac, "mass_scale", file, "aircraft%mass_scale", default=1.0)
    n_prop = _get(ac, "num_propellers", file, "aircraft%num_propellers", kind=int)
    n_wing = _get(ac, "num_wings", file, "aircraft%num_wings", kind=int, default=0)
    n_batt = _get(ac, "num_batteries", file, "aircraft%num_batteries", kind=int, default=1)
    if n_prop < 1:
        raise PhysicsError(f"num_propellers must be at least 1, got {n_prop}", file=file,
                           path="aircraft%num_propellers")
    loader = table_loader or default_table_loader(search_dirs=[Path(file).parent] if file else ())

    def f(key, default=None):
        return _get(ac, key, file, f"aircraft%{key}", default=default)

    mass = f("mass") * ms
    cg = [f("x_cm") * ls, f("y_cm") * ls, f("z_cm") * ls]
    iscale = ms * ls * ls
    inertia = inertia_tensor(
        f("ixx") * iscale, f("iyy") * iscale, f("izz") * iscale,
        f("ixy", 0.0) * iscale, f("ixz", 0.0) * iscale, f("iyz", 0.0) * iscale,
    )
    areas = [f("x_fuseuu", 0.0) * ls * ls, f("y_fusevv", 0.0) * ls * ls, f("z_fuseww", 0.0) * ls * ls]
    center = [f("x_fuse", cg[0] / ls) * ls, f("y_fuse", cg[1] / ls) * ls, f("z_fuse", cg[2] / ls) * ls]
    batteries = _batteries(nl, n_batt, file)
    props = []
    eta_values = set()
    for i, p in enumerate(_indexed(nl, "propeller", n_prop, file), start=1):
        prop, eta = _propeller(p, i, n_batt, ls, iscale, loader, file)
        props.append(prop)
        if eta is not None:
            eta_values.add(eta)
    if len(eta_values) > 1:
        raise PhysicsError(f"propellers use different efficiency_ESC values {sorted(eta_values)!r}; "
                           "one value is supported", file=file)
    wings = [_wing(w, i, ls, settings, file)
             for i, w in enumerate(_indexed(nl, "wing", n_wing, file) if n_wing else [], start=1)]
    name = str(ac.get("cname", "")) or (Path(file).stem if file else "namelist")
    try:
        return AircraftModel(
            name=name,
            mass_kg=mass,
            cg_m=cg,
            inertia_kg_m2=inertia,
            propellers=props,
            wings=wings,
            batteries=batteries,
            drag_areas_m2=areas,
            drag_center_m=center,
            esc_efficiency=eta_values.pop() if eta_values else None,
            settings=settings,
            source=str(file or ""),
        )
    except ValueError as err:
        raise PhysicsError(str(err), file=file) from None


def model_from_namelist_file(path, *, table_loader=None, settings: FDMSettings = DEFAULT_SETTINGS) -> AircraftModel:
    """Read ``path`` and build the model (see :func:`model_from_namelist`).

    Raises
    ------
    PhysicsError
        The file cannot be read or is malformed.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise PhysicsError(f"cannot read the namelist: {err.strerror or err}", file=str(path)) from None
    text = data.decode("utf-8", errors="replace")
    if b"\0" in data or text.count("\ufffd") > max(8, len(text) // 100):  # a stray Latin-1 byte is fine
        raise PhysicsError("not a text file; an SwRI namelist (*.inp) is text starting '&aircraft_data'",
                           file=str(path))
    nl = parse_namelist(text, file=str(path))
    return model_from_namelist(nl, file=str(path), table_loader=table_loader, settings=settings)
