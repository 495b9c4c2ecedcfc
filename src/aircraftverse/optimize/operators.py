"""Variation operators on design trees that keep every candidate valid.

Mutations (one is picked by weight, see :class:`VariationRates`):

* ``param``: one float or bool field of the hub, a segment or a wing: a Gaussian step of
  ``step`` × the generator's range of that field (clipped to the range), or with probability
  ``resample`` a fresh draw from the generator's distribution (so point masses such as the −90°
  bend stay reachable);
* ``pair``: a motor/propeller swap along the catalog's pairing table (same motor with another
  paired propeller, same propeller with another paired motor, or any pair);
* ``battery``: another battery (the fuselage is re-sized for it); ``fuselage``: single ↔ dual battery;
* ``choice``: a wing's type, NACA profile or servo;
* ``subtree``: a segment replaced by a fresh generator draw of the same source (general / centre);
* ``hub``: another allowed hub type, keeping the arms that fit its fields.

Crossovers of two parents: a sub-tree of one replaced by a sub-tree of the same source from the
other (``xsub``), the other's fuselage and battery (``xfuse``), or, for equal hub types, the
hub's arms taken field by field from either parent (``xhub``).

Every child is re-sized (battery-driven fuselage), checked against the structural limits,
validated (:func:`aircraftverse.design.validate`) and compiled; a child that fails is dropped.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..design import nodes as n
from ..design.compile import compile_netlist
from ..design.generator import GenerationError, Generator
from ..design.gen_random import RandomStream
from ..design.validate import Limits, count_parts, validate
from ..errors import AircraftVerseError
from .objectives import StructuralLimits
from .treeops import (
    node_at,
    parameter_sites,
    propulsion_sites,
    replaced,
    segment_sites,
    wing_sites,
)


@dataclass(frozen=True)
class VariationRates:
    """Probabilities and step sizes of the operators [-].

    Attributes
    ----------
    crossover
        Chance that a child starts as a crossover of two parents (else a copy of the first).
    weights
        ``(operator, weight)`` of the mutations.
    step
        Standard deviation of a parameter step as a fraction of the generator's range.
    resample
        Chance that a parameter mutation draws a fresh value instead of stepping.
    max_depth
        Deepest segment nesting a child may have (the generator's designs rarely pass 5).
    """

    crossover: float = 0.5
    weights: tuple[tuple[str, float], ...] = (("param", 0.35), ("pair", 0.2), ("battery", 0.12), ("choice", 0.05),
                                              ("subtree", 0.15), ("hub", 0.05), ("fuselage", 0.08))
    step: float = 0.15
    resample: float = 0.25
    max_depth: int = 10


@dataclass(frozen=True)
class Offspring:
    """A valid child tree and the operators that made it (e.g. ``xsub+pair``)."""

    tree: n.DesignTree
    origin: str


class Variation:
    """The operators, bound to a generator (ranges, choices, sizing) and the structural limits.

    Parameters
    ----------
    generator
        The search's :class:`~aircraftverse.design.generator.Generator` (its configuration gives the
        parameter ranges, the hub types allowed and the component choices).
    catalog
        The catalog (validation and compilation).
    limits
        Count limits every child must meet.
    rates
        Operator probabilities.
    """

    def __init__(self, generator: Generator, catalog, limits: StructuralLimits,
                 rates: VariationRates = VariationRates()):
        self.gen = generator
        self.config = generator.config
        self.catalog = catalog
        self.limits = Limits(limits.min_props, limits.max_props, limits.min_wings, limits.max_wings)
        self.rates = rates
        # segments are drawn from the generator's full hub mix, whatever the allowed hubs are
        self._segments = Generator(self.config.with_hub_types(*n.GENERATED_HUB_TYPES),
                                   components=generator.components)
        comps = generator.components
        self._by_motor: dict[str, list[str]] = {}
        self._by_prop: dict[str, list[str]] = {}
        for prop, motor in comps.prop_motor_pairs:
            self._by_motor.setdefault(motor, []).append(prop)
            self._by_prop.setdefault(prop, []).append(motor)
        self._ops = [name for name, _ in rates.weights]
        w = np.array([p for _, p in rates.weights], dtype=float)
        self._op_p = w / w.sum()

    # ------------------------------------------------------------------ the public operators

    def child(self, first: n.DesignTree, second: n.DesignTree | None, rng: np.random.Generator) -> Offspring | None:
        """A child of one or two parents: maybe a crossover, then 0–3 mutations; None if no valid child came out."""
        tree, ops = first, []
        if second is not None and rng.random() < self.rates.crossover:
            res = self.crossover(first, second, rng)
            if res is not None:
                tree, op = res
                ops.append(op)
        n_mut = int(rng.choice(3, p=(0.5, 0.35, 0.15))) if ops else 1 + int(rng.choice(3, p=(0.6, 0.3, 0.1)))
        for _ in range(n_mut):
            res = self.mutate(tree, rng)
            if res is not None:
                tree, op = res
                ops.append(op)
        if not ops:
            return None
        tree = self._sized(tree)
        return Offspring(tree, "+".join(ops)) if self.is_valid(tree) else None

    def mutate(self, tree: n.DesignTree, rng: np.random.Generator) -> tuple[n.DesignTree, str] | None:
        """One mutation picked by weight; None when it could not change the tree."""
        op = self._ops[int(rng.choice(len(self._ops), p=self._op_p))]
        new = getattr(self, f"_mutate_{op}")(tree, rng)
        return None if new is None or new == tree else (self._sized(new), op)

    def crossover(self, a: n.DesignTree, b: n.DesignTree, rng: np.random.Generator) -> tuple[n.DesignTree, str] | None:
        """One crossover of two parents; None when the parents have nothing to exchange."""
        r = rng.random()
        if a.hub.node_type == b.hub.node_type and len(a.hub.child_fields()) > 1 and r < 0.25:
            values = {f: getattr(b.hub if rng.random() < 0.5 else a.hub, f) for f in a.hub.child_fields()}
            child = dataclasses.replace(a, hub=dataclasses.replace(a.hub, **values))
            return (child, "xhub") if child != a else None
        if r < 0.8:
            sites_a = segment_sites(a, self.config)
            site = sites_a[int(rng.integers(len(sites_a)))]
            donors = [s for s in segment_sites(b, self.config) if s.source == site.source]
            if not donors:
                return None
            donor = donors[int(rng.integers(len(donors)))]
            return replaced(a, site.path, node_at(b, donor.path)), "xsub"
        if a.fuselageWithComponents == b.fuselageWithComponents:
            return None
        return dataclasses.replace(a, fuselageWithComponents=b.fuselageWithComponents), "xfuse"

    def is_valid(self, tree: n.DesignTree) -> bool:
        """Allowed hub, depth, counts within the limits, no validation problem, and it compiles."""
        if tree.hub.node_type not in self.config.hub_types:
            return False
        if max(s.depth for s in segment_sites(tree, self.config)) > self.rates.max_depth:
            return False
        lim = self.limits
        c = count_parts(tree)
        if not (lim.min_props <= c.propellers <= lim.max_props and lim.min_wings <= c.wings <= lim.max_wings):
            return False
        if validate(tree, self.catalog, lim):
            return False
        try:
            compile_netlist(tree, self.catalog)
        except AircraftVerseError:
            return False
        return True

    def draw_segment(self, source: str, rng: np.random.Generator) -> n.MainSegment | None:
        """A fresh segment as the generator's ``source`` segment generator draws it (a hub child of a raw draw)."""
        for _ in range(20):
            try:
                tree = self._segments.draw_tree(rng)
            except GenerationError:
                continue
            sites = [s for s in segment_sites(tree, self.config) if s.depth == 1 and s.source == source]
            if sites:
                return node_at(tree, sites[int(rng.integers(len(sites)))].path)
        return None

    # ------------------------------------------------------------------ mutations

    def _sized(self, tree: n.DesignTree) -> n.DesignTree:
        return self.gen.size(tree) if self.config.size_fuselage else tree

    def _distribution(self, cls_name: str, field: str):
        params = self.config.parameters
        return params.get(f"{cls_name}.{field}") or params.get(field)

    def _mutate_param(self, tree, rng):
        sites = parameter_sites(tree)
        if not sites:
            return None
        site = sites[int(rng.integers(len(sites)))]
        node = node_at(tree, site.path)
        old = getattr(node, site.field)
        if site.kind == "bool":
            new = not old
        else:
            dist = self._distribution(site.cls_name, site.field)
            if dist is None:
                return None
            lo, hi = (float(v) for v in dist.support())
            if rng.random() < self.rates.resample or hi <= lo:
                new = float(dist.sample(RandomStream(rng)))
            else:
                new = float(np.clip(old + rng.normal() * self.rates.step * (hi - lo), lo, hi))
        return replaced(tree, site.path, dataclasses.replace(node, **{site.field: new}))

    def _mutate_pair(self, tree, rng):
        sites = propulsion_sites(tree)
        if not sites:
            return None
        path = sites[int(rng.integers(len(sites)))]
        node = node_at(tree, path)
        motor, prop = node.motor.motorType, node.prop.propType
        r = rng.random()
        options = ([(p, motor) for p in self._by_motor.get(motor, []) if p != prop] if r < 0.4 else
                   [(prop, m) for m in self._by_prop.get(prop, []) if m != motor] if r < 0.8 else [])
        if not options:
            options = list(self.gen.components.prop_motor_pairs)
        new_prop, new_motor = options[int(rng.integers(len(options)))]
        return replaced(tree, path, dataclasses.replace(node, motor=n.Motor(new_motor), prop=n.Prop(new_prop)))

    def _mutate_battery(self, tree, rng):
        fwc = tree.fuselageWithComponents
        choices = [b for b in self.gen.components.batteries if b != fwc.battery.batteryType]
        if not choices:
            return None
        battery = n.Battery(choices[int(rng.integers(len(choices)))])
        return dataclasses.replace(tree, fuselageWithComponents=dataclasses.replace(fwc, battery=battery))

    def _mutate_fuselage(self, tree, rng):
        fwc = tree.fuselageWithComponents
        others = [t for t in self.config.fuselage_types if t != fwc.node_type]
        if not others or not self.config.size_fuselage:
            return None
        cls = n.FUSELAGE_TYPES[others[int(rng.integers(len(others)))]]
        body_cls = next(f.cls for f in cls.FIELDS if f.name == "fuselage")
        body = body_cls(**{f.name: 0.0 for f in body_cls.FIELDS})  # replaced by the sizing
        return dataclasses.replace(tree, fuselageWithComponents=cls(battery=fwc.battery, fuselage=body))

    def _mutate_choice(self, tree, rng):
        sites = wing_sites(tree)
        if not sites:
            return None
        path = sites[int(rng.integers(len(sites)))]
        node = node_at(tree, path)
        comps = self.gen.components
        what = int(rng.integers(3))
        if what == 0:
            field, leaf, names = "wingType", "wing", comps.wing_types
        elif what == 1:
            field, leaf, names = "nacaProfile", "wing", comps.naca_profiles
        else:
            field, leaf, names = "servoType", "servo", comps.servos
        part = getattr(node, leaf)
        choices = [c for c in names if c != getattr(part, field)]
        if not choices:
            return None
        new_part = dataclasses.replace(part, **{field: choices[int(rng.integers(len(choices)))]})
        return replaced(tree, path + (leaf,), new_part)

    def _mutate_subtree(self, tree, rng):
        sites = segment_sites(tree, self.config)
        site = sites[int(rng.integers(len(sites)))]
        seg = self.draw_segment(site.source, rng)
        return None if seg is None else replaced(tree, site.path, seg)

    def _mutate_hub(self, tree, rng):
        hub = tree.hub
        others = [h for h in self.config.hub_types if h != hub.node_type]
        if not others:
            return None
        name = others[int(rng.integers(len(others)))]
        cls = n.HUB_TYPES[name]
        sources = self.config.sources_of(name)
        arms: dict[str, list[n.MainSegment]] = {}
        for site in segment_sites(tree, self.config):
            if site.depth == 1:
                arms.setdefault(site.source, []).append(node_at(tree, site.path))
        values = {}
        for spec in cls.FIELDS:
            if spec.kind == "float":
                dist = self._distribution(name, spec.name)
                if dist is None:
                    return None
                values[spec.name] = float(dist.sample(RandomStream(rng)))
            elif spec.kind == "segment":
                have = arms.get(sources[spec.name], [])
                seg = have[int(rng.integers(len(have)))] if have and rng.random() < 0.8 else None
                values[spec.name] = seg if seg is not None else self.draw_segment(sources[spec.name], rng)
                if values[spec.name] is None:
                    return None
        return dataclasses.replace(tree, hub=cls(**values))
