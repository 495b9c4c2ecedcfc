"""The probabilistic design generator that produced AircraftVerse (spec §2.7–2.8), made extensible.

The default configuration reproduces the original ``DefaultUAV2Generator`` in distribution:

* hub: uniform over the 10 generated hub types; fuselage: uniform {single, dual battery};
* each hub child comes from the *general* segment generator G or, for the centre-line fields of a
  hub (``CENTER_FIELDS``: fields attached to a Forward/Backward connector), from the *centre*
  generator C;
* G: 0.7 → terminal (PropArm 0.5, AngledPropArm 0.2, AngledWingArm 0.2, WingArm 0.1),
  0.3 → uniform over 9 recursive types whose children come from G, except the CrossSegment's
  ``sideSegment``, which comes from C (the original passes ``!center`` to the side child);
* C: 0.7 → terminal (PropArm 0.2, AngledPropArm "0.5" = the remaining 0.8), 0.3 → uniform over 5
  recursive types whose children come from C, except the CrossSegment side, which comes from G;
* every parameter from the table of spec §2.7 (:data:`DEFAULT_PARAMETERS`), (propeller, motor)
  pairs uniform over the catalog's pairing table, batteries, servos, wing types and NACA profiles
  uniform over the catalog;
* rejection sampling of whole designs whose propeller / wing counts after symmetry expansion fall
  outside [``min_props``, ``max_props``] / [``min_wings``, ``max_wings``] (1–16 / 0–12);
* then, unlike the raw original but like the released dataset, the battery-driven fuselage sizing
  of :mod:`aircraftverse.design.sizing` (``size_fuselage=False`` turns it off).

Reproducibility: design ``k`` of seed ``s`` depends on ``(s, k)`` only, through
``numpy.random.SeedSequence([s, k])``: one spawned child gives the 32 hex digits of the name
``design_<k>_<hex>`` (formatted as a version-4 UUID, as the original's ``uuid4``), the other one the
random stream of the tree, redraws included. So designs can be generated in any order, in
parallel, or resumed, and the same (seed, k) always gives the same bytes.

Extending (see ``docs/generator.md``):

>>> from aircraftverse.design.generator import DEFAULT_CONFIG, Generator, Uniform
>>> cfg = DEFAULT_CONFIG.with_parameters({"Wing.span": Uniform(500.0, 1500.0)})  # a parameter
>>> cfg = cfg.with_segment("general", p_terminal=0.8)                          # a probability
>>> cfg = cfg.with_hub_types("ConnectedHub4_Sym", "ConnectedHub6_Sym")            # restrict hubs
>>> def quad_arm(ctx):                                   # a custom segment generator
...     return ctx.node("PropArm")                       # default parameter draws, no recursion
>>> cfg = cfg.with_segment_generators(general=quad_arm)
>>> gen = Generator(cfg)                                 # doctest: +SKIP
>>> gen.design(seed=0, k=1).hub.mainSegment.node_type    # doctest: +SKIP
'PropArm'
"""

from __future__ import annotations

import dataclasses
import logging
import uuid
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np

from ..errors import AircraftVerseError, NetlistError
from . import nodes as n
from .gen_random import Categorical, Constant, Distribution, RandomStream, Uniform, UniformChoice, categorical_pick
from .sizing import SIZING_RULES, FuselageSizingRules, battery_dimensions_mm, size_fuselage, sized_name
from .validate import count_parts

__all__ = [
    "CENTER",
    "DEFAULT_CONFIG",
    "DEFAULT_PARAMETERS",
    "GENERAL",
    "Categorical",
    "ComponentChoices",
    "Constant",
    "Draw",
    "DrawContext",
    "GenerationError",
    "Generator",
    "GeneratorConfig",
    "GrammarSegmentGenerator",
    "RandomStream",
    "SegmentGenerator",
    "Uniform",
    "UniformChoice",
    "design_name",
    "design_streams",
    "raw_trees",
]

logger = logging.getLogger(__name__)
logger.addHandler(logging.NullHandler())

FUSELAGE_GROUP_TYPES = ("SingleBatteryFuselageWithComponents", "DualBatteryFuselageWithComponents")


#: most designs one generate or build call may draw (AircraftVerse has 27,714; a million evaluated
#: designs would be about 2 TB of files)
MAX_DESIGNS = 1_000_000


class GenerationError(AircraftVerseError):
    """The generator could not produce a design (e.g. no accepted draw within ``max_attempts``)."""


class _Rejected(Exception):
    """Internal: abandon the current draw (too deep / too large); it counts as a rejection."""


# --------------------------------------------------------------------------- default tables

_THREE_RIGHT_ANGLES = UniformChoice((90.0, 180.0, 270.0))
#: bend angles: 0.7 → −90° (straight down); 0.3 → U(−135°, 135°) [deg]
BEND_ANGLE = Categorical(((0.7, -90.0), (0.3, Uniform(-135.0, 135.0))))
#: branch and ConnectedHub3 angles: 0.4 → 120° (Y); 0.4 → 180° (T); 0.2 → U(45°, 180°) [deg]
BRANCH_ANGLE = Categorical(((0.4, 120.0), (0.4, 180.0), (0.2, Uniform(45.0, 180.0))))
_U_ARM = Uniform(50.0, 500.0)
_U_BATTERY_X = Uniform(-100.0, 100.0)
_ZERO = Constant(0.0)

#: Parameter distributions of spec §2.7, keyed ``"<Class>.<field>"`` or ``"<field>"`` (any class).
#: Lengths in mm, angles in degrees. Catalog choices (``Battery.batteryType``, ``Servo.servoType``,
#: ``Wing.wingType``, ``Wing.nacaProfile``, ``prop_motor_pair``) default to uniform picks over the
#: catalog and can be overridden with the same keys. Keys marked "hook" belong to node types the
#: default never generates (RotatedArmSegment, ConnectedHub3_Sym) and are used only if enabled.
DEFAULT_PARAMETERS: Mapping[str, Distribution] = MappingProxyType({
    "armLength": _U_ARM,
    "arm1Length": _U_ARM,
    "arm2Length": _U_ARM,                                   # DoubleBendSegment
    "AngledWingArm.arm2Length": Uniform(50.0, 200.0),        # the riser
    "angle": BEND_ANGLE,                                      # (Double/Sideways)Bend(WithTop)Segment
    "BranchSegment_Sym.angle": BRANCH_ANGLE,
    "BranchSegment_Asym.angle": BRANCH_ANGLE,
    "BranchWithTopSegment_Sym.angle": BRANCH_ANGLE,
    "BranchWithTopSegment_Asym.angle": BRANCH_ANGLE,
    "ConnectedHub3_2_1.angle": BRANCH_ANGLE,
    "ConnectedHub3_Sym.angle": BRANCH_ANGLE,                  # hook
    "RotatedArmSegment.armLength": Uniform(50.0, 100.0),      # hook
    "RotatedArmSegment.rot": Categorical(((0.8, _THREE_RIGHT_ANGLES), (0.2, Uniform(0.0, 260.0)))),  # hook
    "FlangeWithSide.offset": Uniform(-50.0, 50.0),
    "FlangeWithSide.angle": Categorical(((0.7, 0.0), (0.2, _THREE_RIGHT_ANGLES), (0.1, Uniform(0.0, 360.0)))),
    "Wing.span": Uniform(200.0, 2000.0),
    "Wing.chordInner": Uniform(100.0, 500.0),
    "Wing.chordOuter": Uniform(50.0, 200.0),
    "Wing.taperOffset": UniformChoice((True, False)),
    "Wing.aileronBias": Uniform(0.1, 1.0),
    "Wing.flapBias": Uniform(0.1, 1.0),
    "Wing.load": Uniform(100.0, 1000.0),
    "Wing.tubeOffset": Uniform(10.0, 90.0),
    "Wing.tubeRot": Categorical(((0.5, 270.0), (0.5, Uniform(220.0, 320.0)))),
    "length": Uniform(50.0, 200.0),
    "vertDiameter": Uniform(50.0, 200.0),
    "horzDiameter": Uniform(120.0, 200.0),
    "floorHeight": Uniform(10.0, 100.0),                     # then min(·, vertDiameter / 2)
    "batteryX": _U_BATTERY_X,
    "battery1X": _U_BATTERY_X,
    "battery2X": _U_BATTERY_X,
    **{f"{name}{axis}": _ZERO for name in ("battery", "battery1", "battery2") for axis in "Y"},
    **{f"{s}{axis}": _ZERO for s in ("rpm", "autoPilot", "current", "voltage", "gps", "vario") for axis in "XY"},
})

#: keys whose default comes from the catalog (see :class:`ComponentChoices`)
CATALOG_KEYS = ("Battery.batteryType", "Servo.servoType", "Wing.wingType", "Wing.nacaProfile", "prop_motor_pair")


# --------------------------------------------------------------------------- components


@dataclass(frozen=True)
class ComponentChoices:
    """The catalog choices the generator picks from (uniformly, unless a parameter overrides them).

    Attributes
    ----------
    prop_motor_pairs
        ``(propeller, motor)`` rows of the pairing table, in file order (906 in the catalog).
    batteries, servos, wing_types, naca_profiles
        Names to pick from (56, 27, 2 and 68 in the catalog; profiles are 4-digit strings).
    battery_dimensions_mm
        ``battery → (LENGTH, WIDTH, THICKNESS)`` [mm] for the fuselage sizing.
    """

    prop_motor_pairs: tuple[tuple[str, str], ...]
    batteries: tuple[str, ...]
    servos: tuple[str, ...]
    wing_types: tuple[str, ...]
    naca_profiles: tuple[str, ...]
    battery_dimensions_mm: Mapping[str, tuple[float, float, float]] = field(default_factory=dict, repr=False)

    def __post_init__(self):
        for name in ("prop_motor_pairs", "batteries", "servos", "wing_types", "naca_profiles"):
            value = tuple(getattr(self, name))
            if not value:
                raise ValueError(f"ComponentChoices.{name} is empty; the generator needs at least one choice")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "prop_motor_pairs", tuple((str(p), str(m)) for p, m in self.prop_motor_pairs))
        object.__setattr__(self, "battery_dimensions_mm", MappingProxyType(dict(self.battery_dimensions_mm)))

    @classmethod
    def from_catalog(cls, catalog=None) -> "ComponentChoices":
        """The choices of a :class:`~aircraftverse.catalog.Catalog` (``None``: the project's catalog).

        Pairs whose propeller or motor is missing from the catalog are dropped (none are in the
        project's catalog), as the original keeps only rows present in ``components_v2.json``.
        """
        if catalog is None:
            from ..catalog import Catalog

            catalog = Catalog.load()
        props, motors = catalog.propellers, catalog.motors
        pairs = []
        for row in catalog.prop_motor_pairs:
            p, m = row.propeller, row.motor
            if p in props and m in motors:
                pairs.append((p, m))
        batteries = tuple(catalog.batteries)
        return cls(
            prop_motor_pairs=tuple(pairs),
            batteries=batteries,
            servos=tuple(catalog.servos),
            wing_types=tuple(catalog.wing_types),
            naca_profiles=tuple(catalog.airfoils),
            battery_dimensions_mm={b: battery_dimensions_mm(catalog.batteries[b]) for b in batteries},
        )


# --------------------------------------------------------------------------- segment generators


class SegmentGenerator(Protocol):
    """A segment generator: any callable ``(ctx: DrawContext) -> MainSegment``.

    It draws one segment (and, through ``ctx.segment(...)``, its children) using only ``ctx``'s
    randomness, so that designs stay reproducible.
    """

    def __call__(self, ctx: "DrawContext") -> n.MainSegment: ...


@dataclass(frozen=True)
class GrammarSegmentGenerator:
    """The original's segment generators G and C: terminal or recursive, then a node type.

    Parameters
    ----------
    p_terminal
        Probability of a terminal segment [-]; recursive otherwise (0.7 in G and C).
    terminals
        ``(weight, node_type)`` of the terminal types, picked with ``categoricalPick`` semantics
        (the last one takes the remaining mass) [-].
    recursive
        The recursive node types, picked uniformly.
    children
        Name of the segment generator the children come from (``"general"`` / ``"center"``).
    child_overrides
        ``((node_type, field), generator_name)`` exceptions to ``children`` (the CrossSegment side).
    """

    p_terminal: float
    terminals: tuple[tuple[float, str], ...]
    recursive: tuple[str, ...]
    children: str
    child_overrides: tuple[tuple[tuple[str, str], str], ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "terminals", tuple((float(p), str(t)) for p, t in self.terminals))
        object.__setattr__(self, "recursive", tuple(self.recursive))
        object.__setattr__(self, "child_overrides",
                           tuple(((str(a), str(b)), str(s)) for (a, b), s in self.child_overrides))
        if not 0.0 <= self.p_terminal <= 1.0:
            raise ValueError(f"p_terminal must lie in [0, 1], got {self.p_terminal!r}")
        if not self.terminals and self.p_terminal > 0:
            raise ValueError("terminals is empty but p_terminal > 0")
        if not self.recursive and self.p_terminal < 1:
            raise ValueError("recursive is empty but p_terminal < 1")
        for p, t in self.terminals:
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"terminal weight of {t!r} must lie in [0, 1], got {p!r}")
        for t in (*(t for _, t in self.terminals), *self.recursive, *(a for (a, _), _ in self.child_overrides)):
            if t not in n.SEGMENT_TYPES:
                raise ValueError(f"unknown segment type {t!r}; expected one of: {', '.join(n.SEGMENT_TYPES)}")
        sources = {}
        for (t, f), s in self.child_overrides:
            sources.setdefault(t, {})[f] = s
        object.__setattr__(self, "_sources", MappingProxyType(sources))

    def effective_terminal_probabilities(self) -> dict[str, float]:
        """``node_type → P(type | terminal)`` after the last-takes-the-rest rule [-]."""
        return dict(zip((t for _, t in self.terminals), Categorical(self.terminals).effective_probabilities()))

    def __call__(self, ctx: "DrawContext") -> n.MainSegment:
        """Draw one segment: terminal/recursive, its type, then the node with default parameters."""
        s = ctx.stream
        s.site = "segment"
        if s.random() < self.p_terminal:
            s.site = "segment.terminal"
            node_type = categorical_pick(s, self.terminals)
        else:
            s.site = "segment.recursive"
            node_type = s.pick(self.recursive)
        return ctx.node(node_type, self.children, **self._sources.get(node_type, _NO_OVERRIDES))


_NO_OVERRIDES: Mapping[str, str] = MappingProxyType({})

_RECURSIVE_GENERAL = (
    "BendSegment", "DoubleBendSegment", "SidewaysBendSegment", "SidewaysBendWithTopSegment",
    "BranchSegment_Sym", "BranchWithTopSegment_Sym", "CrossSegment", "BranchSegment_Asym",
    "BranchWithTopSegment_Asym",
)

#: the general segment generator G of spec §2.7
GENERAL = GrammarSegmentGenerator(
    p_terminal=0.7,
    terminals=((0.5, "PropArm"), (0.2, "AngledPropArm"), (0.2, "AngledWingArm"), (0.1, "WingArm")),
    recursive=_RECURSIVE_GENERAL,
    children="general",
    child_overrides=((("CrossSegment", "sideSegment"), "center"),),
)
#: the centre segment generator C of spec §2.7 (weights written 0.2/0.5 → effective 0.2/0.8)
CENTER = GrammarSegmentGenerator(
    p_terminal=0.7,
    terminals=((0.2, "PropArm"), (0.5, "AngledPropArm")),
    recursive=("CrossSegment", "BendSegment", "DoubleBendSegment", "BranchSegment_Sym", "BranchWithTopSegment_Sym"),
    children="center",
    child_overrides=((("CrossSegment", "sideSegment"), "general"),),
)


# --------------------------------------------------------------------------- configuration


def _hub_sources(hub_cls: type[n.ConnectedHub]) -> dict[str, str]:
    """Generator name of each child field of a hub: ``CENTER_FIELDS`` → centre, others → general.

    Hub types the original never generates have no ``CENTER_FIELDS``; for them a field attached
    to a Forward/Backward connector is taken as a centre field (the rule the generated hubs obey).
    """
    centre = set(hub_cls.CENTER_FIELDS)
    if not hub_cls.GENERATED:
        centre |= {f for f, cat in hub_cls.CONNECTORS if cat in ("F", "B")}
    return {f.name: ("center" if f.name in centre else "general") for f in hub_cls.FIELDS if f.kind == "segment"}


def _known_parameter_keys() -> set[str]:
    keys = set(CATALOG_KEYS)
    classes = [*n.LEAF_TYPES, *n.SEGMENT_TYPES.values(), *n.HUB_TYPES.values()]
    for cls in classes:
        for f in cls.FIELDS:
            if f.kind in ("float", "str", "bool"):
                keys.add(f.name)
                keys.add(f"{cls.__name__}.{f.name}")
    return keys


_KNOWN_KEYS = _known_parameter_keys()


@dataclass(frozen=True)
class GeneratorConfig:
    """Everything that defines the generated distribution; the default is the original's.

    Parameters
    ----------
    hub_types
        Hub node types to pick from, uniformly (default: the 10 generated types of spec §2.3).
    fuselage_types
        Fuselage-with-components node types to pick from, uniformly (default: single and dual).
    segment_generators
        Named segment generators (``"general"`` = G and ``"center"`` = C by default); hub fields
        and recursive children refer to them by name (see :class:`SegmentGenerator`).
    hub_sources
        Optional ``hub_type → {field: generator name}`` overriding which generator draws each
        child of a hub (default: ``CENTER_FIELDS`` from "center", the others from "general").
    parameters
        Parameter distributions by key (see :data:`DEFAULT_PARAMETERS`); ``"<Class>.<field>"``
        keys win over ``"<field>"`` keys.
    min_props, max_props, min_wings, max_wings
        Rejection limits on the numbers of propellers / wings after symmetry expansion [-]
        (defaults 1, 16, 0, 12 as in the original CLI).
    size_fuselage
        Apply the battery-driven fuselage sizing of the released dataset (default True).
    mark_sized_name
        Append the dataset's ``_s`` / ``_dw`` suffix to the names of sized designs (default False).
    sizing_rules
        Constants of the sizing (default: the ones that reproduce the dataset).
    max_attempts
        Draws per design before :class:`GenerationError` (default 10,000; the default
        configuration needs 1.2 on average).
    max_depth, max_segments
        A draw deeper / with more distinct segments than this is abandoned and counts as a
        rejection (guards against configurations whose recursion does not terminate; with the
        defaults the chance of reaching them is below 1e-19: the expected number of segments at
        depth d is at most 0.5**d).
    """

    hub_types: tuple[str, ...] = n.GENERATED_HUB_TYPES
    fuselage_types: tuple[str, ...] = FUSELAGE_GROUP_TYPES
    segment_generators: Mapping[str, SegmentGenerator] = field(
        default_factory=lambda: MappingProxyType({"general": GENERAL, "center": CENTER})
    )
    hub_sources: Mapping[str, Mapping[str, str]] = field(default_factory=lambda: MappingProxyType({}))
    parameters: Mapping[str, Distribution] = field(default_factory=lambda: DEFAULT_PARAMETERS)
    min_props: int = 1
    max_props: int = 16
    min_wings: int = 0
    max_wings: int = 12
    size_fuselage: bool = True
    mark_sized_name: bool = False
    sizing_rules: FuselageSizingRules = SIZING_RULES
    max_attempts: int = 10_000
    max_depth: int = 64
    max_segments: int = 5_000

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "hub_types", tuple(self.hub_types))
        set_(self, "fuselage_types", tuple(self.fuselage_types))
        set_(self, "segment_generators", MappingProxyType(dict(self.segment_generators)))
        set_(self, "hub_sources", MappingProxyType({h: MappingProxyType(dict(m)) for h, m in self.hub_sources.items()}))
        set_(self, "parameters", MappingProxyType(dict(self.parameters)))
        if not self.hub_types:
            raise ValueError("hub_types is empty; name at least one of: " + ", ".join(n.HUB_TYPES))
        for h in self.hub_types:
            if h not in n.HUB_TYPES:
                raise ValueError(f"unknown hub type {h!r} in hub_types; expected one of: {', '.join(n.HUB_TYPES)}")
        for f in self.fuselage_types:
            if f not in n.FUSELAGE_TYPES:
                raise ValueError(f"unknown fuselage type {f!r}; expected one of: {', '.join(n.FUSELAGE_TYPES)}")
        if not self.fuselage_types:
            raise ValueError("fuselage_types is empty; name at least one of: " + ", ".join(n.FUSELAGE_TYPES))
        for name, gen in self.segment_generators.items():
            if not callable(gen):
                raise TypeError(f"segment generator {name!r} must be callable (ctx) -> MainSegment, got {gen!r}")
        needed = {s for h in self.hub_types for s in self.sources_of(h).values()}
        for name, gen in self.segment_generators.items():
            if isinstance(gen, GrammarSegmentGenerator):
                needed |= {gen.children, *(s for _, s in gen.child_overrides)}
        missing = needed - set(self.segment_generators)
        if missing:
            raise ValueError(
                f"segment generator(s) {sorted(missing)} are referenced but not defined; "
                f"defined: {sorted(self.segment_generators)}"
            )
        for key, dist in self.parameters.items():
            if key not in _KNOWN_KEYS:
                warnings.warn(f"unknown generator parameter key {key!r} is never used "
                              f"(keys look like 'armLength' or 'Wing.span')", stacklevel=3)
            if not hasattr(dist, "sample"):
                raise TypeError(f"parameter {key!r} must be a distribution with .sample(stream), got {dist!r}")
        if not (0 <= self.min_props <= self.max_props):
            raise ValueError(f"need 0 <= min_props <= max_props, "
                             f"got min_props={self.min_props!r}, max_props={self.max_props!r}")
        if not (0 <= self.min_wings <= self.max_wings):
            raise ValueError(f"need 0 <= min_wings <= max_wings, "
                             f"got min_wings={self.min_wings!r}, max_wings={self.max_wings!r}")
        if self.max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {self.max_attempts!r}")

    def sources_of(self, hub_type: str) -> dict[str, str]:
        """Generator name for each child field of ``hub_type``."""
        sources = _hub_sources(n.HUB_TYPES[hub_type])
        sources.update(self.hub_sources.get(hub_type, {}))
        return sources

    # -- convenience copies (the config itself is immutable) --------------------------------

    def with_parameters(self, parameters: Mapping[str, Distribution] | None = None, /,
                        **more: Distribution) -> "GeneratorConfig":
        """A copy with some parameter distributions replaced (keys as in :data:`DEFAULT_PARAMETERS`)."""
        merged = {**self.parameters, **(parameters or {}), **more}
        return dataclasses.replace(self, parameters=merged)

    def with_segment_generators(self, **generators: SegmentGenerator) -> "GeneratorConfig":
        """A copy with named segment generators added or replaced (e.g. ``general=my_gen``)."""
        return dataclasses.replace(self, segment_generators={**self.segment_generators, **generators})

    def with_segment(self, name: str, **changes) -> "GeneratorConfig":
        """A copy where the :class:`GrammarSegmentGenerator` ``name`` has some fields changed.

        Examples
        --------
        >>> DEFAULT_CONFIG.with_segment("general", p_terminal=0.75).segment_generators["general"].p_terminal
        0.75
        """
        gen = self.segment_generators.get(name)
        if not isinstance(gen, GrammarSegmentGenerator):
            raise TypeError(f"segment generator {name!r} is {type(gen).__name__}, not a GrammarSegmentGenerator; "
                            "replace it with with_segment_generators() instead")
        return self.with_segment_generators(**{name: dataclasses.replace(gen, **changes)})

    def with_hub_types(self, *hub_types: str) -> "GeneratorConfig":
        """A copy that picks uniformly among ``hub_types`` only."""
        return dataclasses.replace(self, hub_types=hub_types)

    def with_limits(self, *, min_props=None, max_props=None, min_wings=None, max_wings=None) -> "GeneratorConfig":
        """A copy with some rejection limits changed."""
        changes = {k: v for k, v in dict(min_props=min_props, max_props=max_props,
                                          min_wings=min_wings, max_wings=max_wings).items() if v is not None}
        return dataclasses.replace(self, **changes)


#: the original generator's configuration (plus the dataset's fuselage sizing)
DEFAULT_CONFIG = GeneratorConfig()


# --------------------------------------------------------------------------- seeding


def design_streams(seed: int, k: int) -> tuple[str, np.random.Generator]:
    """The name hex digits and the tree's random generator of design ``k`` of ``seed``.

    Both come from ``SeedSequence([seed, k]).spawn(2)``: child 0 → 16 bytes formatted as a
    version-4 UUID (32 hex digits), child 1 → a PCG64 generator.
    """
    _check_seed(seed, k)
    entropy = [int(seed), int(k)]  # the two children of SeedSequence([seed, k]).spawn(2), built directly
    name_ss = np.random.SeedSequence(entropy, spawn_key=(0,))
    tree_ss = np.random.SeedSequence(entropy, spawn_key=(1,))
    raw = name_ss.generate_state(4, np.uint32).tobytes()
    hex_digits = uuid.UUID(bytes=raw, version=4).hex
    return hex_digits, np.random.Generator(np.random.PCG64(tree_ss))


def design_name(seed: int, k: int) -> str:
    """``design_<k>_<32 hex>``, a function of ``(seed, k)`` only.

    Examples
    --------
    >>> design_name(0, 1) == design_name(0, 1) != design_name(1, 1)
    True
    """
    return f"design_{k}_{design_streams(seed, k)[0]}"


def _check_seed(seed, k) -> None:
    for label, v in (("seed", seed), ("k", k)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ValueError(f"{label} must be a non-negative integer, got {v!r}")


# --------------------------------------------------------------------------- drawing


class DrawContext:
    """What a segment generator sees while one design is drawn.

    Attributes
    ----------
    stream
        The :class:`RandomStream` of this design (``random()``, ``uniform(a, b)``, ``pick(seq)``);
        use it (or ``rng``) for every random choice.
    rng
        The underlying :class:`numpy.random.Generator` (same state as ``stream``; mixing both is
        deterministic too).
    config
        The :class:`GeneratorConfig`.
    components
        The :class:`ComponentChoices`.
    depth
        Nesting depth of the segment being drawn (1 for a hub child).
    """

    __slots__ = ("stream", "config", "components", "depth", "_sampler", "_segments")

    def __init__(self, sampler: "_Sampler", stream: RandomStream):
        self._sampler = sampler
        self.stream = stream
        self.config = sampler.config
        self.components = sampler.components
        self.depth = 0
        self._segments = 0

    @property
    def rng(self) -> np.random.Generator:
        """The numpy generator behind ``stream``."""
        return self.stream.rng

    def segment(self, generator: str = "general") -> n.MainSegment:
        """Draw one segment from the named segment generator (children recurse through here)."""
        self._segments += 1
        if self.depth >= self.config.max_depth or self._segments > self.config.max_segments:
            raise _Rejected
        self.depth += 1
        try:
            return self._sampler.generators[generator](self)
        finally:
            self.depth -= 1

    def node(self, node_type: str, children: str = "general", **field_sources: str) -> n.MainSegment:
        """Build a segment of ``node_type`` with default parameter draws (in field order).

        Parameters
        ----------
        node_type
            A segment type name (``"PropArm"``, ``"CrossSegment"``, …).
        children
            Name of the segment generator every child field is drawn from.
        **field_sources
            Exceptions for single child fields, e.g. ``sideSegment="center"``.

        Examples
        --------
        The original centre generator's CrossSegment: ``ctx.node("CrossSegment", "center",
        sideSegment="general")``.
        """
        cls = n.SEGMENT_TYPES.get(node_type)
        if cls is None:
            raise ValueError(f"unknown segment type {node_type!r}; expected one of: {', '.join(n.SEGMENT_TYPES)}")
        return self._sampler.build(self, cls, children, field_sources)

    def param(self, key: str) -> Any:
        """Draw the parameter ``key`` (e.g. ``"armLength"`` or ``"Wing.span"``)."""
        self.stream.site = key
        if key == "prop_motor_pair":
            return self._sampler.pair.sample(self.stream)
        cls_name, _, fname = key.rpartition(".")
        return self._sampler.distribution(cls_name, fname).sample(self.stream)


@dataclass(frozen=True)
class Draw:
    """An accepted design with how it was obtained.

    Attributes
    ----------
    tree
        The design.
    k
        Its index.
    attempts
        Number of whole-design draws until acceptance (1 = first draw accepted) [-].
    netlist
        The compiled netlist when the draw was made with ``compile=True``, else None.
    """

    tree: n.DesignTree
    k: int
    attempts: int
    netlist: Any = None


class _Sampler:
    """A configuration resolved against the components: per-class field plans, ready to draw."""

    def __init__(self, config: GeneratorConfig, components: ComponentChoices):
        self.config = config
        self.components = components
        self.generators = dict(config.segment_generators)
        self._plans: dict[type, list] = {}
        self._hub_classes = [n.HUB_TYPES[h] for h in config.hub_types]
        self._hub_sources = {h: config.sources_of(h) for h in config.hub_types}
        self._fuselage_classes = [n.FUSELAGE_TYPES[f] for f in config.fuselage_types]
        pairs = components.prop_motor_pairs
        self.pair = config.parameters.get("prop_motor_pair") or UniformChoice(pairs)
        self._catalog_defaults = {
            "Battery.batteryType": UniformChoice(components.batteries),
            "Servo.servoType": UniformChoice(components.servos),
            "Wing.wingType": UniformChoice(components.wing_types),
            "Wing.nacaProfile": UniformChoice(components.naca_profiles),
        }

    def distribution(self, cls_name: str, fname: str) -> Distribution:
        params = self.config.parameters
        qualified = f"{cls_name}.{fname}" if cls_name else fname
        dist = params.get(qualified)
        if dist is None:
            dist = self._catalog_defaults.get(qualified)
        if dist is None:
            dist = params.get(fname)
        if dist is None:
            raise GenerationError(f"no distribution for parameter {qualified!r}; add it with "
                                  f"config.with_parameters({{{qualified!r}: ...}})")
        return dist

    def plan(self, cls: type) -> list:
        plan = self._plans.get(cls)
        if plan is not None:
            return plan
        names = {f.name for f in cls.FIELDS}
        plan = []
        for f in cls.FIELDS:
            if f.kind in ("float", "str", "bool"):
                plan.append((f.name, 0, (f"{cls.__name__}.{f.name}", self.distribution(cls.__name__, f.name))))
            elif f.kind == "leaf" and f.name == "motor" and "prop" in names:
                plan.append((f.name, 2, None))  # draws the (propeller, motor) pair
            elif f.kind == "leaf" and f.name == "prop" and "motor" in names:
                continue
            elif f.kind == "leaf":
                plan.append((f.name, 1, f.cls))
            elif f.kind == "segment":
                plan.append((f.name, 3, None))
            else:  # pragma: no cover - hubs/fuselages are drawn by _Sampler.tree
                raise TypeError(f"cannot plan field {f.name!r} of kind {f.kind!r}")
        self._plans[cls] = plan
        return plan

    def build(self, ctx: DrawContext, cls: type, children: str, overrides: Mapping[str, str] = _NO_OVERRIDES) -> n.Node:
        stream = ctx.stream
        values = {}
        for name, kind, what in self.plan(cls):
            if kind == 0:
                stream.site = what[0]
                values[name] = what[1].sample(stream)
            elif kind == 1:
                values[name] = self.build(ctx, what, children, overrides)
            elif kind == 2:
                stream.site = "prop_motor_pair"
                prop, motor = self.pair.sample(stream)
                values["motor"] = n.Motor(motor)
                values["prop"] = n.Prop(prop)
            else:
                values[name] = ctx.segment(overrides.get(name, children))
        if "floorHeight" in values:  # fuselage: floorHeight = min(U(10, 100), vertDiameter / 2)
            values["floorHeight"] = min(values["floorHeight"], values["vertDiameter"] / 2)
        return cls(**values)

    def tree(self, stream: RandomStream, name: str) -> n.DesignTree:
        ctx = DrawContext(self, stream)
        stream.site = "hub"
        hub_cls = stream.pick(self._hub_classes)
        hub = self.build(ctx, hub_cls, "general", self._hub_sources[hub_cls.__name__])
        stream.site = "fuselage"
        fwc_cls = stream.pick(self._fuselage_classes)
        fwc = self.build(ctx, fwc_cls, "general")
        return n.DesignTree(n.GENERATOR_VERSION, name, hub, fwc)


class Generator:
    """The design generator: a configuration resolved against the catalog, drawing by (seed, k).

    Parameters
    ----------
    config
        A :class:`GeneratorConfig` (default :data:`DEFAULT_CONFIG`, the original's distribution
        plus the dataset's fuselage sizing).
    catalog
        The :class:`~aircraftverse.catalog.Catalog` to take choices from (default: the project's).
    components
        Explicit :class:`ComponentChoices` instead of ``catalog`` (e.g. a restricted set).

    Examples
    --------
    >>> gen = Generator()                                              # doctest: +SKIP
    >>> tree = gen.design(seed=7, k=1)                                 # doctest: +SKIP
    >>> tree == gen.design(seed=7, k=1)                                # doctest: +SKIP
    True
    """

    def __init__(self, config: GeneratorConfig | None = None, catalog=None, *,
                 components: ComponentChoices | None = None):
        self.config = DEFAULT_CONFIG if config is None else config
        if not isinstance(self.config, GeneratorConfig):
            raise TypeError(f"config must be a GeneratorConfig, got {type(self.config).__name__}")
        self.components = components if components is not None else ComponentChoices.from_catalog(catalog)
        self._sampler = _Sampler(self.config, self.components)

    # -- raw draws ---------------------------------------------------------------------------

    def draw_tree(self, rng: np.random.Generator | RandomStream, name: str = "design") -> n.DesignTree:
        """One raw draw: no rejection, no fuselage sizing (the raw original generator's output).

        Raises
        ------
        GenerationError
            If the draw exceeded ``max_depth`` / ``max_segments``.
        """
        stream = rng if isinstance(rng, RandomStream) else RandomStream(rng)
        try:
            return self._sampler.tree(stream, name)
        except _Rejected:
            raise GenerationError(
                f"draw exceeded max_depth={self.config.max_depth} or max_segments={self.config.max_segments}; "
                "the recursion of this configuration may not terminate (raise p_terminal)"
            ) from None

    def is_within_limits(self, tree: n.DesignTree) -> bool:
        """Whether the propeller and wing counts after symmetry expansion are within the limits."""
        c = self.config
        counts = count_parts(tree)
        return c.min_props <= counts.propellers <= c.max_props and c.min_wings <= counts.wings <= c.max_wings

    def size(self, tree: n.DesignTree) -> n.DesignTree:
        """Apply the battery-driven fuselage sizing to ``tree`` (spec §2.7)."""
        fwc = tree.fuselageWithComponents
        dims = self.components.battery_dimensions_mm.get(fwc.battery.batteryType)
        if dims is None:
            raise GenerationError(f"no dimensions for battery {fwc.battery.batteryType!r}; "
                                  "pass ComponentChoices with battery_dimensions_mm, or size_fuselage=False")
        sized = size_fuselage(fwc, *dims, rules=self.config.sizing_rules)
        name = sized_name(tree.name, sized) if self.config.mark_sized_name else tree.name
        return dataclasses.replace(tree, name=name, fuselageWithComponents=sized)

    # -- accepted designs --------------------------------------------------------------------

    def draw(self, seed: int, k: int, *, compile: bool = False) -> Draw:
        """Design ``k`` of ``seed`` with rejection sampling (and sizing, if configured).

        Parameters
        ----------
        seed, k
            Non-negative integers; the result depends on them (and the configuration) only.
        compile
            Also compile each candidate with :func:`~aircraftverse.design.compile.compile_netlist`
            and redraw on :class:`~aircraftverse.errors.NetlistError`, as the original did for any
            ``IllegalDesignException``; the netlist is returned in :attr:`Draw.netlist`.

        Raises
        ------
        GenerationError
            If no draw was accepted within ``max_attempts``.
        """
        hex_digits, rng = design_streams(seed, k)
        return self.draw_from(RandomStream(rng), f"design_{k}_{hex_digits}", k, compile=compile,
                              where=f"seed {seed}, k {k}")

    def draw_from(self, stream: RandomStream, name: str, k: int = 0, *, compile: bool = False,
                  where: str = "") -> Draw:
        """:meth:`draw` from a given stream (a recording or steered one: the generative model's), named ``name``;
        each attempt starts with ``stream.attempt()``."""
        cfg = self.config
        compile_netlist = None
        if compile:
            from .compile import compile_netlist
        for attempt in range(1, cfg.max_attempts + 1):
            stream.attempt()
            try:
                tree = self._sampler.tree(stream, name)
            except _Rejected:
                continue
            if not self.is_within_limits(tree):
                continue
            if cfg.size_fuselage:
                tree = self.size(tree)
            netlist = None
            if compile_netlist is not None:
                try:
                    netlist = compile_netlist(tree)
                except NetlistError as err:
                    logger.debug("design %s (%s): draw %d is illegal (%s); redrawing", name, where, attempt, err)
                    continue
            return Draw(tree, k, attempt, netlist)
        raise GenerationError(
            f"no design within the limits after {cfg.max_attempts} draws ({where or name}); "
            f"props {cfg.min_props}–{cfg.max_props}, wings {cfg.min_wings}–{cfg.max_wings}: "
            "widen the limits or raise max_attempts"
        )

    def design(self, seed: int, k: int) -> n.DesignTree:
        """The accepted design ``k`` of ``seed`` (see :meth:`draw`)."""
        return self.draw(seed, k).tree

    def designs(self, seed: int, n_designs: int, start: int = 1) -> Iterator[n.DesignTree]:
        """Designs ``start … start + n_designs - 1`` of ``seed``, in order."""
        for k in range(start, start + n_designs):
            yield self.draw(seed, k).tree


def raw_trees(generator: Generator, seed: int, n_trees: int) -> Iterator[n.DesignTree]:
    """``n_trees`` raw draws (no rejection, no sizing) from one stream seeded with ``seed``.

    Used for statistics of the raw generator; names are ``raw_<i>``.
    """
    stream = RandomStream(np.random.default_rng(np.random.SeedSequence([seed, 0xC0FFEE])))
    for i in range(n_trees):
        yield generator.draw_tree(stream, f"raw_{i}")

