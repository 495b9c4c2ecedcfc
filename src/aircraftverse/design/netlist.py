"""The low-level netlist (``design_low_level.json``): components, connections, parameters (spec §3.1)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
import json
from pathlib import Path
from typing import NamedTuple

from .._io import read_json, write_atomic
from ..errors import AircraftVerseError, NetlistError
from .jsonfmt import json4s_pretty


def _quote(text: str) -> str:
    if text.isascii() and text.isprintable() and '"' not in text and "\\" not in text:
        return f'"{text}"'
    return json.dumps(text, ensure_ascii=False)


class Component(NamedTuple):
    """One low-level component instance (e.g. ``Motor_3``, type ``Motor``, choice ``t_motor_AT3530KV580``)."""

    instance: str
    type: str
    choice: str


class Connection(NamedTuple):
    """A directed port-to-port edge; the file holds every edge in both directions."""

    from_ci: str
    from_conn: str
    to_ci: str
    to_conn: str


#: largest magnitude a netlist parameter may have (mm, degrees, kg): 100 m, far beyond any design
MAX_PARAMETER_MAGNITUDE = 1e5


class Parameter(NamedTuple):
    """A named parameter value (Scala ``toString`` text) linked to (component, property) targets."""

    name: str
    value: str
    targets: tuple[tuple[str, str], ...]
    optimization: str | None = None


@dataclass(frozen=True)
class Netlist:
    """A design's low-level netlist, the input of the CAD and physics stages."""

    name: str
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]
    parameters: tuple[Parameter, ...]
    extra: dict = field(default_factory=dict, compare=False)

    # ------------------------------------------------------------------ queries

    @cached_property
    def by_instance(self) -> dict[str, Component]:
        """Components keyed by instance name."""
        return {c.instance: c for c in self.components}

    @cached_property
    def properties(self) -> dict[str, dict[str, str]]:
        """``{instance: {property: value text}}`` for every parameter target."""
        out: dict[str, dict[str, str]] = {}
        for p in self.parameters:
            for comp, prop in p.targets:
                out.setdefault(comp, {})[prop] = p.value
        return out

    def property(self, instance: str, prop: str, default: str | None = None) -> str | None:
        """The value text of ``prop`` on ``instance`` (``default`` if not set)."""
        return self.properties.get(instance, {}).get(prop, default)

    @cached_property
    def ports(self) -> dict[str, dict[str, tuple[str, str]]]:
        """``{instance: {port: (other instance, other port)}}`` from the connection list."""
        out: dict[str, dict[str, tuple[str, str]]] = {}
        for c in self.connections:
            out.setdefault(c.from_ci, {})[c.from_conn] = (c.to_ci, c.to_conn)
        return out

    def count(self, component_type: str) -> int:
        """Number of components of a type (e.g. ``"Propeller"``, ``"Wing"``)."""
        return sum(1 for c in self.components if c.type == component_type)

    def check(self, catalog) -> list[str]:
        """Names unknown to the CAD component library (type, choice, connector, property); empty if none."""
        lib = catalog.cad_components
        problems = []
        for c in self.components:
            if c.type not in lib:
                problems.append(f"{c.instance}: unknown component type {c.type!r}")
            elif c.choice not in lib[c.type].choices:
                problems.append(f"{c.instance}: unknown {c.type} choice {c.choice!r}")
        for e in self.connections:
            comp = self.by_instance.get(e.from_ci)
            if comp is None:
                problems.append(f"connection from unknown component {e.from_ci!r}")
            elif comp.type in lib and e.from_conn not in lib[comp.type].connectors:
                problems.append(f"{e.from_ci}: {comp.type} has no connector {e.from_conn!r}")
        for p in self.parameters:
            try:
                value = float(p.value)
            except ValueError:
                value = 0.0  # a text value (e.g. a name) has no range
            if not math.isfinite(value) or abs(value) > MAX_PARAMETER_MAGNITUDE:
                problems.append(f"parameter {p.name}: value {p.value} is out of range, expected a finite number "
                                f"within ±{MAX_PARAMETER_MAGNITUDE:g} (mm, degrees or kg)")
            for inst, prop in p.targets:
                comp = self.by_instance.get(inst)
                if comp is None:
                    problems.append(f"parameter {p.name}: unknown component {inst!r}")
                elif comp.type in lib and prop not in lib[comp.type].params:
                    problems.append(f"parameter {p.name}: {comp.type} has no property {prop!r}")
        return problems

    # ------------------------------------------------------------------ JSON

    def to_dict(self) -> dict:
        """The ``design_low_level.json`` object."""
        params = []
        for p in self.parameters:
            entry = {
                "parameter_name": p.name,
                "value": p.value,
                "component_properties": [
                    {"component_name": c, "component_property": prop} for c, prop in p.targets
                ],
            }
            if p.optimization is not None:
                entry["optimization"] = p.optimization
            params.append(entry)
        return {
            "extra": dict(self.extra),
            "name": self.name,
            "parameters": params,
            "components": [
                {"component_instance": c.instance, "component_type": c.type, "component_choice": c.choice}
                for c in self.components
            ],
            "connections": [
                {"from_ci": c.from_ci, "from_conn": c.from_conn, "to_ci": c.to_ci, "to_conn": c.to_conn}
                for c in self.connections
            ],
        }

    def dumps(self) -> str:
        """The exact ``design_low_level.json`` text (json4s pretty format)."""
        if self.extra:
            return json4s_pretty(self.to_dict())
        # the layout is fixed and every value is a string: write json4s' text directly (fast)
        q = _quote
        out = ["{", '  "extra":{', "    ", "  },", f'  "name":{q(self.name)},', '  "parameters":[']
        for i, p in enumerate(self.parameters):
            out += ["    {", f'      "parameter_name":{q(p.name)},', f'      "value":{q(p.value)},',
                    '      "component_properties":[']
            for j, (comp, prop) in enumerate(p.targets):
                out += ["        {", f'          "component_name":{q(comp)},',
                        f'          "component_property":{q(prop)}',
                        "        }," if j < len(p.targets) - 1 else "        }"]
            if p.optimization is None:
                out.append("      ]")
            else:
                out += ["      ],", f'      "optimization":{q(p.optimization)}']
            out.append("    }," if i < len(self.parameters) - 1 else "    }")
        out += ["  ],", '  "components":[']
        for i, c in enumerate(self.components):
            out += ["    {", f'      "component_instance":{q(c.instance)},', f'      "component_type":{q(c.type)},',
                    f'      "component_choice":{q(c.choice)}', "    }," if i < len(self.components) - 1 else "    }"]
        out += ["  ],", '  "connections":[']
        for i, c in enumerate(self.connections):
            out += ["    {", f'      "from_ci":{q(c.from_ci)},', f'      "from_conn":{q(c.from_conn)},',
                    f'      "to_ci":{q(c.to_ci)},', f'      "to_conn":{q(c.to_conn)}',
                    "    }," if i < len(self.connections) - 1 else "    }"]
        out += ["  ]", "}"]
        return "\n".join(out)

    @classmethod
    def from_dict(cls, obj, file: str | None = None) -> "Netlist":
        """Read a parsed ``design_low_level.json``; malformed input raises :class:`NetlistError`."""

        def need(o, key, kind, path):
            if not isinstance(o, dict) or key not in o:
                raise NetlistError(f"missing field {key!r}", file=file, path=path)
            v = o[key]
            if not isinstance(v, kind):
                raise NetlistError(f"field {key!r} has the wrong type ({type(v).__name__})",
                                   file=file, path=f"{path}.{key}")
            return v

        name = need(obj, "name", str, "")
        comps = tuple(
            Component(need(c, "component_instance", str, f"components[{i}]"),
                      need(c, "component_type", str, f"components[{i}]"),
                      need(c, "component_choice", str, f"components[{i}]"))
            for i, c in enumerate(need(obj, "components", list, ""))
        )
        conns = tuple(
            Connection(*(need(c, k, str, f"connections[{i}]") for k in ("from_ci", "from_conn", "to_ci", "to_conn")))
            for i, c in enumerate(need(obj, "connections", list, ""))
        )
        params = []
        for i, p in enumerate(need(obj, "parameters", list, "")):
            where = f"parameters[{i}]"
            targets = tuple(
                (need(t, "component_name", str, f"{where}.component_properties[{j}]"),
                 need(t, "component_property", str, f"{where}.component_properties[{j}]"))
                for j, t in enumerate(need(p, "component_properties", list, where))
            )
            opt = p.get("optimization")
            if opt is not None and not isinstance(opt, str):
                raise NetlistError("optimization must be a string", file=file, path=f"{where}.optimization")
            params.append(Parameter(need(p, "parameter_name", str, where), need(p, "value", str, where), targets, opt))
        extra = obj.get("extra", {})
        return cls(name, comps, conns, tuple(params), extra if isinstance(extra, dict) else {})


def load_netlist(path) -> Netlist:
    """Read a ``design_low_level.json`` file."""
    try:
        return Netlist.from_dict(read_json(path), file=str(path))
    except AircraftVerseError as err:
        raise err.with_file(path)


def save_netlist(netlist: Netlist, path) -> None:
    """Write ``design_low_level.json`` atomically."""
    write_atomic(Path(path), netlist.dumps())
