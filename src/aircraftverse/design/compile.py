"""Tree → low-level netlist compiler (spec §3): the ``design_low_level.json`` of a design.

The compiler walks the tree once per hub connector (shared objects are compiled once per
attachment, each time under that connector's symmetry category), creating component
instances, connections and parameter links exactly as the original Scala compiler did. Shared
name bases (``Arm_<n>``, ``Flange_<n>``, …) get their numbers in the order the original
generator constructed the tree objects (post-order), so a design's numbering is deterministic.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field

from ..catalog import FUSELAGE_SENSOR_ORDER
from ..errors import NetlistError
from . import nodes as n
from .jsonfmt import scala_value
from .netlist import Component, Connection, Netlist, Parameter
from .symmetry import (
    adjust_angle,
    adjust_offset,
    branch_top_rotation,
    chord_inner_property,
    chord_outer_property,
    get_forward,
    get_left,
    get_right,
    prop_direction,
    prop_type,
)

TUBE = ("Tube", "0394OD_para_tube")
SIDE_FLANGE = AXIAL_FLANGE = ("Flange", "0394_para_flange")
SENSORS = FUSELAGE_SENSOR_ORDER
#: fuselage floor connector of each sensor, and the parameter-name word for it
SENSOR_FIELDS = n.FUSELAGE_SENSOR_FIELDS
#: hub arm connector c_k (k = 1..N) → Side_Connector_j
SIDE_CONNECTOR_OF = {
    2: (1, 2),
    3: (2, 1, 3),
    4: (3, 2, 1, 4),
    5: (3, 2, 1, 4, 5),
    6: (3, 2, 1, 4, 5, 6),
}
CARGO_MASS_KG = 0.5
STUB_LENGTH_MM = 50.0

#: the shared name bases each node type allocates when constructed, in construction order
_BASES = {
    "PropArm": ("Flange", "Arm"),
    "AngledPropArm": ("Arm",),
    "WingArm": ("Wing", "Arm"),
    "AngledWingArm": ("Wing", "Arm", "RotatedArm", "RotatedArm"),
    "RotatedArmSegment": ("RotatedArm",),
    "BendSegment": ("RotatedArm", "RotatedArm"),
    "DoubleBendSegment": ("RotatedArm", "Arm", "RotatedArm"),
    "SidewaysBendSegment": ("Arm",),
    "SidewaysBendWithTopSegment": ("Arm",),
    "CrossSegment": ("Arm",),
    "BranchSegment_Sym": ("Arm", "Branch"),
    "BranchSegment_Asym": ("Arm", "Branch"),
    "BranchWithTopSegment_Sym": ("Arm", "Branch"),
    "BranchWithTopSegment_Asym": ("Arm", "Branch"),
}


def _post_order(seg: n.MainSegment):
    for child in seg.children():
        yield from _post_order(child)
    yield seg


@dataclass
class _Builder:
    """Mutable compiler state for one design."""

    conn_count: int = 0
    instance_count: dict = field(default_factory=lambda: defaultdict(int))
    base_count: int = 0
    components: list = field(default_factory=list)  # (instance, type, choice, [(port, conn)])
    links: list = field(default_factory=list)  # (name, value_text, optimization, instance, property)
    bases: dict = field(default_factory=dict)  # id(node) -> list of base names

    def connection(self) -> int:
        self.conn_count += 1
        return self.conn_count

    def base(self, word: str) -> str:
        self.base_count += 1
        return f"{word}_{self.base_count}"

    def instance(self, base: str) -> str:
        self.instance_count[base] += 1
        return f"{base}_{self.instance_count[base]}"

    def component(self, instance: str, kind: tuple[str, str], **ports) -> str:
        self.components.append((instance, kind[0], kind[1], [(p, c) for p, c in ports.items() if c is not None]))
        return instance

    def link(self, name: str, value, instance: str, prop: str, optimization: str | None = None) -> None:
        self.links.append((name, scala_value(value), optimization, instance, prop))


class _Compiler:
    def __init__(self, tree: n.DesignTree):
        self.tree = tree
        self.b = _Builder()
        self.pwr = self.b.connection()

    # -------------------------------------------------------------- name bases

    def allocate_bases(self) -> None:
        """Give every tree object its shared name bases in construction (post-) order."""
        hub = self.tree.hub
        for name in hub.child_fields():
            for seg in _post_order(getattr(hub, name)):
                if id(seg) not in self.b.bases:
                    self.b.bases[id(seg)] = [self.b.base(w) for w in _BASES[seg.node_type]]
        # the design object allocates two battery-controller bases; only the first is used
        self.battery_controller = self.b.base("BatteryController")
        self.b.base("BatteryController")

    def bases_of(self, seg, *words: str) -> list[str]:
        got = self.b.bases[id(seg)]
        return [got[i] for i in range(len(got))] if not words else [b for b in got if b.rsplit("_", 1)[0] in words]

    # -------------------------------------------------------------- primitives

    def tube(self, base: str, length: float, conn_in: int, conn_out: int, roll: float | None = None,
             roll_suffix: str = "ROT2") -> str:
        inst = self.b.instance(base)
        self.b.component(inst, TUBE, BaseConnection=conn_in, EndConnection=conn_out)
        self.b.link(f"{base}_Length", float(length), inst, "Length", "arm_length")
        if roll is not None:
            self.b.link(f"{inst}_{roll_suffix}", float(roll), inst, "END_ROT")
        return inst

    def bend(self, angle: float, cat, conn_in: int, conn_out: int, top: int | None = None) -> str:
        inst = self.b.instance("Bend")
        ports = {"Side_Connector_1": conn_in, "Side_Connector_2": conn_out}
        if top is not None:
            ports["Top_Connector"] = top
        self.b.component(inst, ("Para_Hub_2", "0394od_para_hub_2"), **ports)
        self.b.link(f"{inst}_CLOCK_ANGLE", math.fmod(180.0 + adjust_angle(cat, angle), 360.0), inst, "ANGHORZCONN")
        return inst

    def motor_prop(self, motor: n.Motor, prop: n.Prop, base_conn: int, cat) -> None:
        m2p = self.b.connection()
        motor_inst = self.b.instance("Motor")
        self.b.component(motor_inst, ("Motor", motor.motorType), Base_Connector=base_conn,
                         MotorPower=self.pwr, Prop_Connector=m2p)
        self.b.link("ControlChannelAuto", -1, motor_inst, "CONTROL_CHANNEL")
        prop_inst = self.b.instance("Propeller")
        self.b.component(prop_inst, ("Propeller", prop.propType), MOTOR_CONNECTOR_CS_IN=m2p)
        self.b.link(*prop_direction(cat), prop_inst, "Direction")
        self.b.link(*prop_type(cat), prop_inst, "Prop_type")

    def wing(self, seg, wing: n.Wing, servo: n.Servo, conn_tube: int, cat) -> None:
        base = self.bases_of(seg, "Wing")[0]
        inst = self.b.instance(base)
        s2w = self.b.connection()
        self.b.component(inst, ("Wing", wing.wingType), Wing_Tube_Connector=conn_tube, Wing_Servo_Connector=s2w)
        servo_inst = self.b.instance("Servo")
        self.b.component(servo_inst, ("Servo", servo.servoType), Connector=s2w)
        link = self.b.link
        link(f"{inst}_TUBE_ROT", adjust_angle(cat, wing.tubeRot), inst, "TUBE_ROTATION")
        link(f"{inst}_TUBE_OFFSET", adjust_offset(cat, wing.tubeOffset, wing.span), inst, "TUBE_OFFSET")
        link(f"{base}_NACA_Profile", wing.nacaProfile, inst, "NACA_Profile")
        link(f"NACA_{wing.nacaProfile}_THICKNESS", _naca_thickness(wing.nacaProfile), inst, "THICKNESS")
        link(f"{base}_SPAN", wing.span, inst, "SPAN", "wing_span")
        link(f"{base}_AILERON_BIAS", wing.aileronBias, inst, "AILERON_BIAS", "wing_aileron_bias")
        link(f"{base}_CHORD_INNER", wing.chordInner, inst, chord_inner_property(cat), "wing_chord_inner")
        link(f"{base}_CHORD_OUTER", wing.chordOuter, inst, chord_outer_property(cat), "wing_chord_outer")
        link(f"{base}_FLAP_BIAS", wing.flapBias, inst, "FLAP_BIAS", "wing_flap_bias")
        link(f"{base}_TAPER_OFFSET", 0 if wing.taperOffset else 1, inst, "TAPER_OFFSET")
        link(f"{base}_LOAD", wing.load, inst, "LOAD", "wing_load")

    # -------------------------------------------------------------- segments

    def segment(self, seg: n.MainSegment, conn_in: int, cat) -> None:
        getattr(self, f"_{seg.node_type}")(seg, conn_in, cat)

    def _PropArm(self, seg: n.PropArm, conn_in, cat):
        flange_base, arm_base = self.bases_of(seg)
        a, m = self.b.connection(), self.b.connection()
        self.tube(arm_base, seg.armLength, conn_in, a)
        inst = self.b.instance(flange_base)
        self.b.component(inst, SIDE_FLANGE, SideConnector=a, TopConnector=m)
        self.b.link(f"{inst}_CLOCK_ANGLE", adjust_angle(cat, seg.flange.angle), inst, "SIDE_ANGLE")
        self.motor_prop(seg.motor, seg.prop, m, cat)

    def _AngledPropArm(self, seg: n.AngledPropArm, conn_in, cat):
        (arm_base,) = self.bases_of(seg)
        a, m = self.b.connection(), self.b.connection()
        self.tube(arm_base, seg.armLength, conn_in, a)
        self.b.component(self.b.instance("Flange"), AXIAL_FLANGE, TopConnector=m, BottomConnector=a)
        self.motor_prop(seg.motor, seg.prop, m, cat)

    def _WingArm(self, seg, conn_in, cat, length=None):
        arm_base = self.bases_of(seg, "Arm")[0]
        t = self.b.connection()
        self.tube(arm_base, seg.armLength if length is None else length, conn_in, t)
        self.wing(seg, seg.wing, seg.servo, t, cat)

    def _bend_segment(self, rot_bases, angle, length, conn_in, cat, then):
        c1, c2, c3, c4 = (self.b.connection() for _ in range(4))
        self.tube(rot_bases[0], length, conn_in, c1, roll=adjust_angle(cat, 90.0))
        self.bend(angle, cat, c1, c2)
        self.tube(rot_bases[1], STUB_LENGTH_MM, c2, c3, roll=adjust_angle(cat, 270.0))
        self.bend(0.0, cat, c3, c4)
        then(c4)

    def _AngledWingArm(self, seg: n.AngledWingArm, conn_in, cat):
        rot_bases = self.bases_of(seg, "RotatedArm")
        self._bend_segment(rot_bases, 90.0, seg.arm1Length, conn_in, cat,
                           lambda c: self._WingArm(seg, c, cat, length=seg.arm2Length))

    def _BendSegment(self, seg: n.BendSegment, conn_in, cat):
        self._bend_segment(self.bases_of(seg), seg.angle, seg.armLength, conn_in, cat,
                           lambda c: self.segment(seg.mainSegment, c, cat))

    def _DoubleBendSegment(self, seg: n.DoubleBendSegment, conn_in, cat):
        rot1, arm, rot2 = self.bases_of(seg)
        c = [self.b.connection() for _ in range(6)]
        self.tube(rot1, seg.arm1Length, conn_in, c[0], roll=adjust_angle(cat, 90.0))
        self.bend(seg.angle, cat, c[0], c[1])
        self.tube(arm, seg.arm2Length, c[1], c[2])
        self.bend(360.0 - seg.angle, cat, c[2], c[3])
        self.tube(rot2, STUB_LENGTH_MM, c[3], c[4], roll=adjust_angle(cat, 270.0))
        self.bend(0.0, cat, c[4], c[5])
        self.segment(seg.mainSegment, c[5], cat)

    def _RotatedArmSegment(self, seg: n.RotatedArmSegment, conn_in, cat):
        (rot,) = self.bases_of(seg)
        c1, c2 = self.b.connection(), self.b.connection()
        self.tube(rot, seg.armLength, conn_in, c1, roll=adjust_angle(cat, seg.rot))
        self.bend(0.0, cat, c1, c2)
        self.segment(seg.mainSegment, c2, cat)

    def _SidewaysBendSegment(self, seg: n.SidewaysBendSegment, conn_in, cat):
        (arm,) = self.bases_of(seg)
        c1, c2 = self.b.connection(), self.b.connection()
        self.tube(arm, seg.armLength, conn_in, c1)
        self.bend(seg.angle, cat, c1, c2)
        self.segment(seg.mainSegment, c2, cat)

    def _SidewaysBendWithTopSegment(self, seg: n.SidewaysBendWithTopSegment, conn_in, cat):
        (arm,) = self.bases_of(seg)
        c1, c2, c3 = (self.b.connection() for _ in range(3))
        self.tube(arm, seg.armLength, conn_in, c1)
        self.bend(seg.angle, cat, c1, c2, top=c3)
        self.segment(seg.mainSegment, c2, cat)
        self.segment(seg.topSegment, c3, cat)

    def _CrossSegment(self, seg: n.CrossSegment, conn_in, cat):
        (arm,) = self.bases_of(seg)
        h, left, right, fwd = (self.b.connection() for _ in range(4))
        self.tube(arm, seg.armLength, conn_in, h)
        self.b.component(self.b.instance("Cross"), ("Para_Hub_4", "0394od_para_hub_4"),
                         Side_Connector_3=h, Side_Connector_4=left, Side_Connector_2=right, Side_Connector_1=fwd)
        self.segment(seg.sideSegment, left, get_left(cat))
        self.segment(seg.sideSegment, right, get_right(cat))
        self.segment(seg.centerSegment, fwd, get_forward(cat))

    def _branch(self, seg, conn_in, cat, left_child, right_child, top_child=None):
        arm, branch = self.bases_of(seg)
        c1, c2, c3 = (self.b.connection() for _ in range(3))
        c4 = self.b.connection() if top_child is not None else None
        self.tube(arm, seg.armLength, conn_in, c1)
        inst = self.b.instance(branch)
        sc1, sc3 = (c2, c3) if cat == "L" else (c3, c2)
        ports = {"Side_Connector_2": c1, "Side_Connector_1": sc1, "Side_Connector_3": sc3}
        if c4 is not None:
            ports["Top_Connector"] = c4
        self.b.component(inst, ("Para_Hub_3", "0394od_para_hub_3"), **ports)
        self.b.link(f"{branch}_ANGHORZCONN", (360.0 - seg.angle) / 2.0, inst, "ANGHORZCONN")
        self.segment(left_child, c2, get_left(cat))
        self.segment(right_child, c3, get_right(cat))
        if top_child is not None:
            fixed = self.b.base("FixedRotationArm")
            c5, c6 = self.b.connection(), self.b.connection()
            self.tube(fixed, STUB_LENGTH_MM, c4, c5, roll=branch_top_rotation(cat, seg.angle), roll_suffix="ROT")
            self.bend(0.0, cat, c5, c6)
            self.segment(top_child, c6, get_forward(cat))

    def _BranchSegment_Sym(self, seg, conn_in, cat):
        self._branch(seg, conn_in, cat, seg.mainSegment, seg.mainSegment)

    def _BranchSegment_Asym(self, seg, conn_in, cat):
        self._branch(seg, conn_in, cat, seg.frontSegment, seg.rearSegment)

    def _BranchWithTopSegment_Sym(self, seg, conn_in, cat):
        self._branch(seg, conn_in, cat, seg.mainSegment, seg.mainSegment, seg.topSegment)

    def _BranchWithTopSegment_Asym(self, seg, conn_in, cat):
        self._branch(seg, conn_in, cat, seg.leftSegment, seg.rightSegment, seg.topSegment)

    # -------------------------------------------------------------- design

    def fuselage(self, f2h: int) -> None:
        group = self.tree.fuselageWithComponents
        fus = group.fuselage
        dual = isinstance(group, n.DualBatteryFuselageWithComponents)
        if fus.floorHeight > fus.vertDiameter / 2.0:
            raise NetlistError(
                f"floorHeight {fus.floorHeight} exceeds vertDiameter/2 = {fus.vertDiameter / 2.0} (IllegalDesign)",
                path="fuselageWithComponents.fuselage.floorHeight",
            )
        bat = self.b.connection()
        floor = {k: self.b.connection() for k in range(1, 9)}
        ports = {"BottomConnector": f2h, "FloorConnector1": floor[1]}
        if dual:
            ports["FloorConnector2"] = floor[2]
        ports.update({f"FloorConnector{k}": floor[k] for k in range(3, 9)})
        fuse = self.b.component(self.b.instance("Fuselage"), ("UAV_Fuselage", "capsule_fuselage"), **ports)
        link = self.b.link
        link("FUSELAGE_LENGTH", fus.length, fuse, "FUSE_CYL_LENGTH", "fuselage_length")
        link("FUSELAGE_VERT_DIAMETER", fus.vertDiameter, fuse, "VERT_DIAMETER", "fuselage_vert")
        link("FUSELAGE_HORZ_DIAMETER", fus.horzDiameter, fuse, "HORZ_DIAMETER", "fuselage_horz")
        link("FUSELAGE_FLOOR_HEIGHT", fus.floorHeight, fuse, "FLOOR_HEIGHT", "fuselage_floor_height")
        if dual:
            for k in (1, 2):
                for axis, disp in (("X", "LENGTH"), ("Y", "WIDTH")):
                    link(f"FUSELAGE_BATTERY{k}_{axis}_OFFSET", getattr(fus, f"battery{k}{axis}"), fuse,
                         f"FLOOR_CONNECTOR_{k}_DISP_{disp}", f"fuselage_battery_{axis.lower()}")
        else:
            for axis, disp in (("X", "LENGTH"), ("Y", "WIDTH")):
                link(f"FUSELAGE_BATTERY_{axis}_OFFSET", getattr(fus, f"battery{axis}"), fuse,
                     f"FLOOR_CONNECTOR_1_DISP_{disp}", f"fuselage_battery_{axis.lower()}")
        for k, (attr, word) in enumerate(SENSOR_FIELDS, start=3):
            for axis, disp in (("X", "LENGTH"), ("Y", "WIDTH")):
                link(f"FUSELAGE_{word}_{axis}_OFFSET", getattr(fus, f"{attr}{axis}"), fuse,
                     f"FLOOR_CONNECTOR_{k}_DISP_{disp}", f"fuselage_sensor_{axis.lower()}")
        link("BODY_ROT_ANGLE", float(self.tree.hub.rot), fuse, "BOTTOM_CONNECTOR_ROTATION")
        for k in range(1, group.N_BATTERIES + 1):
            self.b.component(self.b.instance("Battery"), ("Battery", group.battery.batteryType),
                             Bottom_Connector=floor[k], PowerBus=bat)
        for k, sensor in enumerate(SENSORS, start=3):
            self.b.component(self.b.instance("Sensor"), ("Sensor", sensor), SensorConnector=floor[k])
        self.b.component(self.b.instance(self.battery_controller), ("BatteryController", "BatteryController"),
                         MotorPower=self.pwr, BatteryPower=bat)

    def hub(self, f2h: int) -> None:
        hub = self.tree.hub
        h2c, oc = self.b.connection(), self.b.connection()
        arm_conns = [self.b.connection() for _ in range(hub.N)]
        ports = {"Top_Connector": f2h, "Bottom_Connector": h2c, "Orient_Connector": oc}
        for k, j in enumerate(SIDE_CONNECTOR_OF[hub.N]):
            ports[f"Side_Connector_{j}"] = arm_conns[k]
        ports = dict(sorted(ports.items(), key=lambda kv: kv[0]))
        main = self.b.component(self.b.instance("MainHub"), (f"Para_Hub_{hub.N}", f"0394od_para_hub_{hub.N}"), **ports)
        if hub.N == 3:
            self.b.link("MainHub_ANGHORZCONN", (360.0 - hub.angle) / 2.0, main, "ANGHORZCONN")
        self.b.component("Orient", ("Orient", "Orient"), ORIENTCONN=oc)
        self.b.link("BODY_ROT_ANGLE", float(hub.rot), "Orient", "Z_ANGLE")
        for (child, cat), conn in zip(hub.connector_children(), arm_conns):
            self.segment(child, conn, cat)
        c2g = self.b.connection()
        self.b.component("CargoCase", ("CargoCase", "CargoCase"), CargoConnector=c2g, Case2HubConnector=h2c)
        self.b.link("CargoCaseRotation", 360.0 - float(hub.rot), "CargoCase", "Rotation")
        self.b.component("Cargo", ("Cargo", "Cargo"), CargoConnector=c2g)
        self.b.link("CargoMass", CARGO_MASS_KG, "Cargo", "WEIGHT")

    def run(self) -> Netlist:
        self.allocate_bases()
        f2h = self.b.connection()
        self.fuselage(f2h)
        self.hub(f2h)
        return Netlist(
            name=self.tree.name,
            components=_sorted_components(self.b.components),
            connections=_connections(self.b.components),
            parameters=_group_parameters(self.b.links),
        )


def _naca_thickness(profile: str) -> int:
    if len(profile) != 4 or not profile.isdigit():
        raise NetlistError(f"NACA profile must be 4 digits, got {profile!r}")
    return int(profile[2:])


def _sorted_components(components) -> tuple[Component, ...]:
    return tuple(sorted((Component(i, t, c) for i, t, c, _ in components), key=lambda c: c.instance))


def _connections(components) -> tuple[Connection, ...]:
    ports_of = defaultdict(list)
    for inst, _t, _c, ports in components:
        for port, conn in ports:
            ports_of[conn].append((inst, port))
    edges = []
    for conn, ports in ports_of.items():
        first = ports[0]
        for other in ports[1:]:
            a, b = first, other
            if b[0] == "Orient":  # Direct2CAD workaround: Orient is always the from side
                a, b = b, a
            edges.append(Connection(a[0], a[1], b[0], b[1]))
    _check_connected(components, edges)
    edges.sort(key=lambda e: e.from_ci)
    return tuple(edges) + tuple(Connection(e.to_ci, e.to_conn, e.from_ci, e.from_conn) for e in edges)


def _check_connected(components, edges) -> None:
    parent = {c[0]: c[0] for c in components}

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for e in edges:
        parent[find(e.from_ci)] = find(e.to_ci)
    roots = {find(x) for x in parent}
    if len(roots) > 1:
        raise NetlistError(f"the component graph is not connected ({len(roots)} parts)")


def _group_parameters(links) -> tuple[Parameter, ...]:
    groups: dict = {}
    for name, value, opt, inst, prop in links:
        groups.setdefault((name, value, opt), []).append((inst, prop))
    params = [Parameter(name, value, tuple(targets), opt) for (name, value, opt), targets in groups.items()]
    params.sort(key=lambda p: p.name)
    return tuple(params)


def compile_netlist(tree: n.DesignTree, catalog=None) -> Netlist:
    """Compile a design tree to its low-level netlist (``design_low_level.json``).

    Parameters
    ----------
    tree
        The design.
    catalog
        If given, every component type, choice, connector and property is checked against its
        CAD component library (``components_v2.json`` plus ``Wing_horiz_hole``).

    Raises
    ------
    NetlistError
        For an illegal design (floor higher than half the fuselage height, bad NACA profile,
        disconnected component graph, a name unknown to the component library).
    """
    netlist = _Compiler(tree).run()
    if catalog is not None:
        problems = netlist.check(catalog)
        if problems:
            more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
            raise NetlistError(problems[0] + more)
    return netlist
