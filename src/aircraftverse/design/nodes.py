"""Typed node classes of the UAV2 design grammar (spec §2.3–2.5).

Field names are the grammar's own (camelCase, exactly as in ``design_tree.json``) and field
order is constructor order = JSON order = sequence order. Lengths are in mm and angles in
degrees, as in the files. Nodes are frozen dataclasses; a node object that appears once in
the tree but is attached to several hub connectors is compiled once per connector (this is
how the grammar encodes symmetry).
"""

from __future__ import annotations

import typing
from dataclasses import dataclass, fields
from typing import ClassVar, Literal

GENERATOR_VERSION = "UAV2_gen12"

Category = Literal["L", "R", "F", "B"]
FieldKind = Literal["float", "str", "bool", "leaf", "segment", "hub", "fuselage"]


@dataclass(frozen=True)
class FieldSpec:
    """One field of a node: its JSON name, kind and (for objects) the class or base class."""

    name: str
    kind: FieldKind
    cls: type | None = None


class Node:
    """Base of every grammar object; ``FIELDS`` lists the fields in constructor order."""

    FIELDS: ClassVar[tuple[FieldSpec, ...]] = ()
    #: True for objects written with a ``node_type`` (hubs, segments, fuselage groups)
    POLYMORPHIC: ClassVar[bool] = False

    @property
    def node_type(self) -> str:
        """The ``node_type`` written in the JSON (the class name)."""
        return type(self).__name__


SCALAR_EXPECTED = {"float": "a number", "str": "a string", "bool": "true or false"}


def scalar_value(kind: FieldKind, value):
    """The value of a scalar field of ``kind`` (ints accepted for numbers), or None if it has the wrong type."""
    if kind == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return None
        try:
            return float(value)
        except OverflowError:   # an integer literal beyond the float range
            return None
    if kind == "bool":
        return value if isinstance(value, bool) else None
    return value if isinstance(value, str) else None


def _field_kind(tp) -> tuple[FieldKind, type | None]:
    if tp is float:
        return "float", None
    if tp is str:
        return "str", None
    if tp is bool:
        return "bool", None
    if isinstance(tp, type):
        if issubclass(tp, MainSegment):
            return "segment", tp
        if issubclass(tp, ConnectedHub):
            return "hub", tp
        if issubclass(tp, FuselageWithComponents):
            return "fuselage", tp
        if issubclass(tp, Node):
            return "leaf", tp
    raise TypeError(f"unsupported field type {tp!r}")


def _finish(classes) -> None:
    """Fill ``FIELDS`` of every node class from its annotations."""
    for cls in classes:
        hints = typing.get_type_hints(cls)
        cls.FIELDS = tuple(FieldSpec(f.name, *_field_kind(hints[f.name])) for f in fields(cls))


# --------------------------------------------------------------------------- leaf objects


@dataclass(frozen=True)
class Motor(Node):
    """Motor choice of a propeller arm."""

    motorType: str


@dataclass(frozen=True)
class Prop(Node):
    """Propeller choice of a propeller arm."""

    propType: str


@dataclass(frozen=True)
class FlangeWithSide(Node):
    """Side-mount flange; ``offset`` [mm] never reaches the netlist, ``angle`` [deg] is its clock angle."""

    offset: float
    angle: float


@dataclass(frozen=True)
class Wing(Node):
    """Wing parameters (lengths in mm, angles in degrees, load in N, biases in [0, 1])."""

    wingType: str
    nacaProfile: str
    span: float
    chordInner: float
    chordOuter: float
    taperOffset: bool
    aileronBias: float
    flapBias: float
    load: float
    tubeOffset: float
    tubeRot: float


@dataclass(frozen=True)
class Servo(Node):
    """Servo choice of a wing."""

    servoType: str


@dataclass(frozen=True)
class Battery(Node):
    """Battery choice of the fuselage (a dual-battery fuselage carries two of it)."""

    batteryType: str


#: the fuselage's sensor fields (``<field>X`` / ``<field>Y`` offsets) and the netlist parameter word of each, in
#: mounting order (floor connectors 3..8; the sensors themselves: ``catalog.FUSELAGE_SENSOR_ORDER``)
FUSELAGE_SENSOR_FIELDS = (("rpm", "RPM"), ("autoPilot", "AUTOPILOT"), ("current", "CURRENT"),
                          ("voltage", "VOLTAGE"), ("gps", "GPS"), ("vario", "VARIO"))


@dataclass(frozen=True)
class SingleBatteryFuselage(Node):
    """Capsule fuselage with one battery; all values in mm."""

    length: float
    vertDiameter: float
    horzDiameter: float
    floorHeight: float
    batteryX: float
    batteryY: float
    rpmX: float
    rpmY: float
    autoPilotX: float
    autoPilotY: float
    currentX: float
    currentY: float
    voltageX: float
    voltageY: float
    gpsX: float
    gpsY: float
    varioX: float
    varioY: float


@dataclass(frozen=True)
class DualBatteryFuselage(Node):
    """Capsule fuselage with two batteries; all values in mm."""

    length: float
    vertDiameter: float
    horzDiameter: float
    floorHeight: float
    battery1X: float
    battery1Y: float
    battery2X: float
    battery2Y: float
    rpmX: float
    rpmY: float
    autoPilotX: float
    autoPilotY: float
    currentX: float
    currentY: float
    voltageX: float
    voltageY: float
    gpsX: float
    gpsY: float
    varioX: float
    varioY: float


# --------------------------------------------------------------------------- segments


class MainSegment(Node):
    """Base of the 14 recursive arm segment types (spec §2.4)."""

    POLYMORPHIC = True
    #: child segment fields, in constructor order
    CHILD_FIELDS: ClassVar[tuple[str, ...]] = ()

    def children(self) -> tuple["MainSegment", ...]:
        """The distinct child segments in constructor order."""
        return tuple(getattr(self, f) for f in self.CHILD_FIELDS)


@dataclass(frozen=True)
class PropArm(MainSegment):
    """Straight tube with a side-mounted motor: propeller axis perpendicular to the tube."""

    armLength: float
    motor: Motor
    prop: Prop
    flange: FlangeWithSide


@dataclass(frozen=True)
class AngledPropArm(MainSegment):
    """Straight tube with an axial motor: propeller axis along the tube."""

    armLength: float
    motor: Motor
    prop: Prop


@dataclass(frozen=True)
class WingArm(MainSegment):
    """Tube ending in a wing."""

    armLength: float
    wing: Wing
    servo: Servo


@dataclass(frozen=True)
class AngledWingArm(MainSegment):
    """Arm, bend up 90°, riser, wing on top (= BendSegment(90, arm1Length, WingArm(arm2Length)))."""

    arm1Length: float
    arm2Length: float
    wing: Wing
    servo: Servo


@dataclass(frozen=True)
class RotatedArmSegment(MainSegment):
    """Tube whose far end is rolled by ``rot`` [deg]; in the grammar but never generated."""

    armLength: float
    rot: float
    mainSegment: MainSegment
    CHILD_FIELDS = ("mainSegment",)


@dataclass(frozen=True)
class BendSegment(MainSegment):
    """Tube, then pitch the whole frame by ``angle`` [deg] in the vertical plane."""

    angle: float
    armLength: float
    mainSegment: MainSegment
    CHILD_FIELDS = ("mainSegment",)


@dataclass(frozen=True)
class DoubleBendSegment(MainSegment):
    """Tube, pitch by ``angle``, tube ``arm2Length``, pitch back (a z-step)."""

    angle: float
    arm1Length: float
    arm2Length: float
    mainSegment: MainSegment
    CHILD_FIELDS = ("mainSegment",)


@dataclass(frozen=True)
class SidewaysBendSegment(MainSegment):
    """Tube, then yaw by ``angle`` [deg]."""

    angle: float
    armLength: float
    mainSegment: MainSegment
    CHILD_FIELDS = ("mainSegment",)


@dataclass(frozen=True)
class SidewaysBendWithTopSegment(MainSegment):
    """Sideways bend plus a child leaving the bend hub perpendicular to its plane."""

    angle: float
    armLength: float
    mainSegment: MainSegment
    topSegment: MainSegment
    CHILD_FIELDS = ("mainSegment", "topSegment")


@dataclass(frozen=True)
class CrossSegment(MainSegment):
    """Tube into a 4-way hub: the side child twice (left and right), the centre child straight on."""

    armLength: float
    sideSegment: MainSegment
    centerSegment: MainSegment
    CHILD_FIELDS = ("sideSegment", "centerSegment")


@dataclass(frozen=True)
class BranchSegment_Sym(MainSegment):
    """Tube into a fork of total opening ``angle`` [deg] with the same child on both prongs."""

    armLength: float
    angle: float
    mainSegment: MainSegment
    CHILD_FIELDS = ("mainSegment",)


@dataclass(frozen=True)
class BranchSegment_Asym(MainSegment):
    """Fork with different children (front → left prong, rear → right prong)."""

    armLength: float
    angle: float
    frontSegment: MainSegment
    rearSegment: MainSegment
    CHILD_FIELDS = ("frontSegment", "rearSegment")


@dataclass(frozen=True)
class BranchWithTopSegment_Sym(MainSegment):
    """Symmetric fork plus a child leaving the fork hub's axis (top)."""

    armLength: float
    angle: float
    mainSegment: MainSegment
    topSegment: MainSegment
    CHILD_FIELDS = ("mainSegment", "topSegment")


@dataclass(frozen=True)
class BranchWithTopSegment_Asym(MainSegment):
    """Asymmetric fork plus a top child."""

    armLength: float
    angle: float
    leftSegment: MainSegment
    rightSegment: MainSegment
    topSegment: MainSegment
    CHILD_FIELDS = ("leftSegment", "rightSegment", "topSegment")


# --------------------------------------------------------------------------- hubs


class ConnectedHub(Node):
    """Base of the 16 root hub types (spec §2.3).

    ``CONNECTORS`` lists, for arm connectors c1…cN in order, the child field attached there and
    its symmetry category; ``N`` is the number of arms.
    """

    POLYMORPHIC = True
    N: ClassVar[int] = 0
    CONNECTORS: ClassVar[tuple[tuple[str, Category], ...]] = ()
    ROT_DEG: ClassVar[float] = 0.0
    #: picked by the default generator (the 10 bold types of spec §2.3)
    GENERATED: ClassVar[bool] = False
    #: the child fields drawn from the centre generator C (spec §2.7)
    CENTER_FIELDS: ClassVar[tuple[str, ...]] = ()

    @property
    def rot(self) -> float:
        """Hub rotation angle [deg], emitted as ``BODY_ROT_ANGLE``."""
        return self.ROT_DEG

    def child_fields(self) -> tuple[str, ...]:
        """The distinct child segment fields in constructor order."""
        return tuple(f.name for f in self.FIELDS if f.kind == "segment")

    def connector_children(self) -> list[tuple[MainSegment, Category]]:
        """(child segment, category) for every arm connector c1…cN in order."""
        return [(getattr(self, name), cat) for name, cat in self.CONNECTORS]


class _Hub3(ConnectedHub):
    @property
    def rot(self) -> float:
        """Hub rotation angle (360 − angle)/2 [deg]."""
        return (360.0 - self.angle) / 2.0


@dataclass(frozen=True)
class ConnectedHub2_Sym_Long(ConnectedHub):
    """Two arms fore and aft (not generated: "not very good")."""

    mainSegment: MainSegment
    N = 2
    CONNECTORS = (("mainSegment", "F"), ("mainSegment", "B"))


@dataclass(frozen=True)
class ConnectedHub2_Sym_Wide(ConnectedHub):
    """Two arms left and right."""

    mainSegment: MainSegment
    N = 2
    ROT_DEG = 90.0
    CONNECTORS = (("mainSegment", "R"), ("mainSegment", "L"))
    GENERATED = True


@dataclass(frozen=True)
class ConnectedHub2_Asym(ConnectedHub):
    """Two different arms fore and aft (not generated)."""

    frontSegment: MainSegment
    rearSegment: MainSegment
    N = 2
    CONNECTORS = (("frontSegment", "F"), ("rearSegment", "B"))


@dataclass(frozen=True)
class ConnectedHub3_Sym(_Hub3):
    """Three identical arms (not generated: "broken")."""

    angle: float
    mainSegment: MainSegment
    N = 3
    CONNECTORS = (("mainSegment", "F"), ("mainSegment", "R"), ("mainSegment", "L"))


@dataclass(frozen=True)
class ConnectedHub3_2_1(_Hub3):
    """A centre arm and a symmetric pair separated by ``angle`` [deg]."""

    angle: float
    centerSegment: MainSegment
    mainSegment: MainSegment
    N = 3
    CONNECTORS = (("centerSegment", "F"), ("mainSegment", "R"), ("mainSegment", "L"))
    GENERATED = True
    CENTER_FIELDS = ("centerSegment",)


@dataclass(frozen=True)
class ConnectedHub4_Sym(ConnectedHub):
    """Four identical arms in an X."""

    mainSegment: MainSegment
    N = 4
    ROT_DEG = 45.0
    CONNECTORS = (("mainSegment", "L"), ("mainSegment", "R"), ("mainSegment", "R"), ("mainSegment", "L"))
    GENERATED = True


@dataclass(frozen=True)
class ConnectedHub4_Sym_Aligned(ConnectedHub):
    """Four identical arms in a +."""

    mainSegment: MainSegment
    N = 4
    CONNECTORS = (("mainSegment", "F"), ("mainSegment", "R"), ("mainSegment", "B"), ("mainSegment", "L"))
    GENERATED = True
    CENTER_FIELDS = ("mainSegment",)


@dataclass(frozen=True)
class ConnectedHub4_2_2(ConnectedHub):
    """An X with a front pair and a rear pair."""

    frontSegment: MainSegment
    rearSegment: MainSegment
    N = 4
    ROT_DEG = 45.0
    CONNECTORS = (("frontSegment", "L"), ("frontSegment", "R"), ("rearSegment", "R"), ("rearSegment", "L"))
    GENERATED = True


@dataclass(frozen=True)
class ConnectedHub4_1_2_1(ConnectedHub):
    """A + with front, middle pair and rear arms."""

    frontSegment: MainSegment
    middleSegment: MainSegment
    rearSegment: MainSegment
    N = 4
    CONNECTORS = (("frontSegment", "F"), ("middleSegment", "R"), ("rearSegment", "B"), ("middleSegment", "L"))
    GENERATED = True
    CENTER_FIELDS = ("frontSegment", "rearSegment")


@dataclass(frozen=True)
class ConnectedHub5_Sym(ConnectedHub):
    """Five identical arms (not generated: hub5 broken in the corpus)."""

    mainSegment: MainSegment
    N = 5
    CONNECTORS = (("mainSegment", "F"), ("mainSegment", "R"), ("mainSegment", "R"),
                  ("mainSegment", "L"), ("mainSegment", "L"))


@dataclass(frozen=True)
class ConnectedHub5_4_1(ConnectedHub):
    """A centre arm and two symmetric pairs (not generated)."""

    centerSegment: MainSegment
    mainSegment: MainSegment
    N = 5
    CONNECTORS = (("centerSegment", "F"), ("mainSegment", "R"), ("mainSegment", "R"),
                  ("mainSegment", "L"), ("mainSegment", "L"))


@dataclass(frozen=True)
class ConnectedHub5_2_2_1(ConnectedHub):
    """A centre arm, a front pair and a rear pair (not generated)."""

    centerSegment: MainSegment
    frontSegment: MainSegment
    rearSegment: MainSegment
    N = 5
    CONNECTORS = (("centerSegment", "F"), ("frontSegment", "R"), ("rearSegment", "R"),
                  ("rearSegment", "L"), ("frontSegment", "L"))


@dataclass(frozen=True)
class ConnectedHub6_Sym(ConnectedHub):
    """Six identical arms, rotated 30°."""

    mainSegment: MainSegment
    N = 6
    ROT_DEG = 30.0
    CONNECTORS = (("mainSegment", "L"), ("mainSegment", "R"), ("mainSegment", "R"),
                  ("mainSegment", "R"), ("mainSegment", "L"), ("mainSegment", "L"))
    GENERATED = True


@dataclass(frozen=True)
class ConnectedHub6_Sym_Aligned(ConnectedHub):
    """Six identical arms with one fore and one aft."""

    mainSegment: MainSegment
    N = 6
    CONNECTORS = (("mainSegment", "F"), ("mainSegment", "R"), ("mainSegment", "R"),
                  ("mainSegment", "B"), ("mainSegment", "L"), ("mainSegment", "L"))
    GENERATED = True
    CENTER_FIELDS = ("mainSegment",)


@dataclass(frozen=True)
class ConnectedHub6_2_2_2(ConnectedHub):
    """Six arms in front, middle and rear pairs."""

    frontSegment: MainSegment
    middleSegment: MainSegment
    rearSegment: MainSegment
    N = 6
    ROT_DEG = 30.0
    CONNECTORS = (("frontSegment", "L"), ("frontSegment", "R"), ("middleSegment", "R"),
                  ("rearSegment", "R"), ("rearSegment", "L"), ("middleSegment", "L"))
    GENERATED = True


@dataclass(frozen=True)
class ConnectedHub6_1_2_2_1(ConnectedHub):
    """Six arms: front centre, front pair, rear pair, rear centre."""

    frontCenterSegment: MainSegment
    frontSegment: MainSegment
    rearSegment: MainSegment
    rearCenterSegment: MainSegment
    N = 6
    CONNECTORS = (("frontCenterSegment", "F"), ("frontSegment", "R"), ("rearSegment", "R"),
                  ("rearCenterSegment", "B"), ("rearSegment", "L"), ("frontSegment", "L"))
    GENERATED = True
    CENTER_FIELDS = ("frontCenterSegment", "rearCenterSegment")


# --------------------------------------------------------------------------- fuselage and design


class FuselageWithComponents(Node):
    """Base of the two fuselage-with-components types (spec §2.5)."""

    POLYMORPHIC = True
    N_BATTERIES: ClassVar[int] = 1


@dataclass(frozen=True)
class SingleBatteryFuselageWithComponents(FuselageWithComponents):
    """Fuselage carrying one battery."""

    battery: Battery
    fuselage: SingleBatteryFuselage
    N_BATTERIES = 1


@dataclass(frozen=True)
class DualBatteryFuselageWithComponents(FuselageWithComponents):
    """Fuselage carrying two batteries of the same type."""

    battery: Battery
    fuselage: DualBatteryFuselage
    N_BATTERIES = 2


@dataclass(frozen=True)
class DesignTree(Node):
    """A whole design (the original's ``UAV2Design``): version, name, hub and fuselage."""

    generator_version: str
    name: str
    hub: ConnectedHub
    fuselageWithComponents: FuselageWithComponents


# --------------------------------------------------------------------------- registries

LEAF_TYPES = (Motor, Prop, FlangeWithSide, Wing, Servo, Battery, SingleBatteryFuselage, DualBatteryFuselage)
SEGMENT_TYPES: dict[str, type[MainSegment]] = {
    c.__name__: c
    for c in (
        PropArm, AngledPropArm, WingArm, AngledWingArm, RotatedArmSegment, BendSegment,
        DoubleBendSegment, SidewaysBendSegment, SidewaysBendWithTopSegment, CrossSegment,
        BranchSegment_Sym, BranchSegment_Asym, BranchWithTopSegment_Sym, BranchWithTopSegment_Asym,
    )
}
HUB_TYPES: dict[str, type[ConnectedHub]] = {
    c.__name__: c
    for c in (
        ConnectedHub2_Sym_Long, ConnectedHub2_Sym_Wide, ConnectedHub2_Asym, ConnectedHub3_Sym,
        ConnectedHub3_2_1, ConnectedHub4_Sym, ConnectedHub4_Sym_Aligned, ConnectedHub4_2_2,
        ConnectedHub4_1_2_1, ConnectedHub5_Sym, ConnectedHub5_4_1, ConnectedHub5_2_2_1,
        ConnectedHub6_Sym, ConnectedHub6_Sym_Aligned, ConnectedHub6_2_2_2, ConnectedHub6_1_2_2_1,
    )
}
FUSELAGE_TYPES: dict[str, type[FuselageWithComponents]] = {
    c.__name__: c for c in (SingleBatteryFuselageWithComponents, DualBatteryFuselageWithComponents)
}
#: the hub types the default generator picks from, in the order of spec §2.3
GENERATED_HUB_TYPES = tuple(name for name, c in HUB_TYPES.items() if c.GENERATED)
TERMINAL_SEGMENT_TYPES = ("PropArm", "AngledPropArm", "WingArm", "AngledWingArm")

_finish((*LEAF_TYPES, *SEGMENT_TYPES.values(), *HUB_TYPES.values(), *FUSELAGE_TYPES.values(), DesignTree))


def base_of(kind: FieldKind) -> dict[str, type[Node]]:
    """The registry of concrete classes for a polymorphic field kind."""
    return {"segment": SEGMENT_TYPES, "hub": HUB_TYPES, "fuselage": FUSELAGE_TYPES}[kind]


def iter_segments(tree: DesignTree):
    """Yield every distinct segment object of the tree in pre-order (shared children once)."""
    stack = [getattr(tree.hub, f) for f in reversed(tree.hub.child_fields())]
    while stack:
        seg = stack.pop()
        yield seg
        stack.extend(reversed(seg.children()))
