"""Reader for the printed output of the original SwRI FDM (``fdm_output*.out``), for validation.

It extracts, per trim pass (straight flight, then each turning radius):

* the per-speed trim blocks (speed, roll, pitch, controls, motor RPM, thrust, motor amps, wing
  loads, accelerations, battery current, total motor power, warning flag);
* the "Summary of no-warning steady state trims" table, as rows of floats;
* the ``#Metrics`` block as a dict.

This is a reader for comparison only: it returns plain dicts and lists of numbers.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import PhysicsError

__all__ = ["read_fdm_output"]

_FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?"


def _floats(text: str) -> list:
    return [float(x.replace("D", "E").replace("d", "e")) for x in re.findall(_FLOAT, text)]


_PER_ROTOR = (("Controls", "controls"), ("Motor RPM", "rpm"), ("Thrust (N)", "thrust"), ("Motor Amps", "motor_amps"),
              ("Wing Ld(N)", "wing_load"))


def _trim_line(trim: dict, s: str) -> None:
    """One stripped line ``s`` of a per-speed trim block, into ``trim``."""
    if s.startswith("UVWdot,PQRdot"):
        trim["acc"] = _floats(s.split(")", 1)[1])
    elif s.startswith("Roll  angle phi") or s.startswith("Roll angle phi"):
        trim["roll_deg"] = _floats(s.split(")", 1)[1])[0]
    elif s.startswith("Pitch angle theta"):
        trim["pitch_deg"] = _floats(s.split(")", 1)[1])[0]
    elif s.startswith("Warning:"):
        trim["warning"] = True
    elif s.startswith("Battery #"):
        m = re.search(r"Current =\s*(" + _FLOAT + ")", s)
        if m:
            trim["battery_current"] = trim.get("battery_current", 0.0) + float(m.group(1))
    elif s.startswith("Total power from batteries"):
        vals = _floats(s)
        trim["battery_power"], trim["motor_power"] = vals[0], vals[1]
    else:
        for label, key in _PER_ROTOR:
            if s.startswith(label):
                trim[key] += _floats(s[len(label):])[2:]
                break


def read_fdm_output(path) -> list:
    """Read an SwRI FDM output file.

    Parameters
    ----------
    path
        The ``.out`` file.

    Returns
    -------
    list of dict
        One dict per trim pass with keys ``radius_m`` (None for straight flight), ``trims``
        (list of per-speed dicts: ``speed``, ``roll_deg``, ``pitch_deg``, ``controls``,
        ``rpm``, ``thrust``, ``motor_amps`` (with the ESC loss, as printed), ``wing_load``,
        ``acc``, ``battery_current``, ``motor_power``, ``warning``), ``summary`` (dict speed →
        list of the printed columns after the speed) and ``metrics`` (dict name → float).

    Raises
    ------
    PhysicsError
        If the file cannot be read or has no trim pass.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as err:
        raise PhysicsError(f"cannot read FDM output: {err.strerror or err}", file=str(path)) from None
    passes: list = []
    cur = None
    trim = None
    mode = None
    for line in lines:
        s = line.strip()
        if s.startswith("This routine finds steady solutions"):
            cur = {"radius_m": None, "trims": [], "summary": {}, "metrics": {}}
            passes.append(cur)
            mode = "trims"
            continue
        if cur is None:
            continue
        if s.startswith("Objective steady state speed"):
            v = _floats(s.split("=", 1)[1])[0]
            trim = {"speed": v, "roll_deg": 0.0, "controls": [], "rpm": [], "thrust": [], "motor_amps": [],
                    "wing_load": [], "warning": False}
            cur["trims"].append(trim)
            continue
        if s.startswith("Turning radius"):
            r = _floats(s)[0]
            cur["radius_m"] = r
            continue
        if s.startswith("Summary of no-warning"):
            mode = "summary"
            trim = None
            continue
        if s.startswith("#Metrics"):
            mode = "metrics"
            continue
        if mode == "metrics":
            if not s:
                if cur["metrics"]:
                    mode = None
                continue
            parts = s.split()
            if len(parts) >= 2:
                try:
                    cur["metrics"][parts[0]] = float(parts[1])
                except ValueError:
                    pass
            continue
        if mode == "summary":
            nums = s.split()
            if nums and re.fullmatch(_FLOAT, nums[0]) and not s.startswith("("):
                vals = _floats(" ".join(x for x in nums if x not in ("SIMPLEX", "ARE", "SIM/MIN", "MINPACK")))
                if len(vals) > 3:
                    cur["summary"][vals[0]] = vals[1:]
            continue
        if trim is not None:
            _trim_line(trim, s)
    if not passes:
        raise PhysicsError("no trim pass ('This routine finds steady solutions') in the file", file=str(path))
    return passes
