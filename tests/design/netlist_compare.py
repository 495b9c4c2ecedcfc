"""Compare two ``design_low_level.json`` objects up to the numeric part of shared name bases."""

from __future__ import annotations

import re
from collections import Counter

_SHARED = re.compile(r"\b(Arm|RotatedArm|Flange|Wing|Branch|BatteryController|FixedRotationArm)_(\d+)(?=_)")


def _renamer(obj):
    numbers: dict[str, set[int]] = {}

    def collect(s):
        for m in _SHARED.finditer(s):
            numbers.setdefault(m.group(1), set()).add(int(m.group(2)))

    for c in obj["components"]:
        collect(c["component_instance"])
    for p in obj["parameters"]:
        collect(p["parameter_name"])
    rank = {(k, v): i for k, vs in numbers.items() for i, v in enumerate(sorted(vs), start=1)}
    return lambda s: _SHARED.sub(lambda m: f"{m.group(1)}_#{rank[(m.group(1), int(m.group(2)))]}", s)


def normalise(obj) -> dict:
    """Rename shared bases by rank and return order-insensitive views of the netlist."""
    r = _renamer(obj)
    comps = sorted((r(c["component_instance"]), c["component_type"], c["component_choice"]) for c in obj["components"])
    params = sorted(
        (r(p["parameter_name"]), p["value"],
         tuple((r(t["component_name"]), t["component_property"]) for t in p["component_properties"]),
         p.get("optimization"))
        for p in obj["parameters"]
    )
    conns = [(r(c["from_ci"]), c["from_conn"], r(c["to_ci"]), c["to_conn"]) for c in obj["connections"]]
    half = len(conns) // 2
    first, second = conns[:half], conns[half:]
    return {
        "name": obj["name"],
        "extra": obj["extra"],
        "components": comps,
        "parameters": params,
        "edges": Counter(first),
        "second_half_is_reverse": second == [(c, d, a, b) for a, b, c, d in first] and len(conns) % 2 == 0,
        "first_half_sorted": _sorted_by_from([c["from_ci"] for c in obj["connections"][:half]]),
    }


def _sorted_by_from(names) -> bool:
    return names == sorted(names)
