"""Place every netlist instance in the CAD frame by walking the netlist from ``MainHub_1`` (spec §4).

The walk is the "turtle" of spec §4.8 driven by the netlist: it carries a state (p, d, x) = (mating
point, unit direction of travel, unit roll reference) from the main hub along each tube, through hubs,
flanges, motors, propellers and wings, and emits each instance with the frame Creo gave it.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache

import numpy as np

from ..catalog import Catalog
from ..design.compile import compile_netlist
from ..design.netlist import Netlist
from .._linalg import matmul
from ..errors import GeometryBuildError
from . import constants as K
from .assembly import Assembly, Part, Propulsor, WingInfo
from .frames import UP, Frame, cross3, rot

_SIDE = re.compile(r"Side_Connector_(\d+)$")


@lru_cache(maxsize=4096)
def mm(x_m: float) -> float:
    """A catalog length [m] in mm, the one conversion between the catalog (SI) and the geometry (mm).

    The catalog holds the corpus figures [mm] divided by 1000; this is the exact inverse: the shortest
    decimal whose thousandth is ``x_m`` (``mm(0.0311000…03) == 31.1``, ``mm(0.0078739…9) == 7.874``),
    so the geometry gets the corpus figures bit for bit.
    """
    y = x_m * 1000.0
    for digits in range(1, 18):
        z = float(f"{y:.{digits}g}")
        if z / 1000.0 == x_m:
            return z
    return y


def _float(netlist: Netlist, inst: str, prop: str, default: float | None = None) -> float:
    val = netlist.property(inst, prop)
    if val is None:
        if default is None:
            raise GeometryBuildError(f"{inst} has no {prop} parameter")
        return default
    try:
        return float(val)
    except ValueError:
        raise GeometryBuildError(f"{inst}.{prop} = {val!r} is not a number") from None


def _hub_n(ctype: str) -> int:
    m = re.match(r"Para_Hub_(\d+)$", ctype)
    if not m:
        raise GeometryBuildError(f"not a hub type: {ctype!r}")
    return int(m.group(1))


def _connector_angle(j: int, a: float) -> float:
    """Hub-local angle of ``Side_Connector_j`` for hub spacing ``a`` = ANGHORZCONN [deg].

    SC3 is at 0, SC2 at A, SC1 at 2A and SC_j (j ≥ 4) at (j − 1)·A (spec §3.3/§4.2/§4.3).
    """
    if j == 1:
        return 2.0 * a
    if j == 2:
        return a
    if j == 3:
        return 0.0
    return (j - 1) * a


class _Walker:
    def __init__(self, netlist: Netlist, catalog: Catalog):
        self.nl = netlist
        self.cat = catalog
        self.parts: list[Part] = []
        self.placed: dict[str, Part] = {}
        self.propulsors: list[Propulsor] = []
        self.wings: list[WingInfo] = []
        self.ports = netlist.ports

    # ---------------------------------------------------------------- helpers
    def comp(self, inst: str):
        try:
            return self.nl.by_instance[inst]
        except KeyError:
            raise GeometryBuildError(f"connection to unknown component {inst!r}") from None

    def emit(self, inst: str, kind: str, frame: Frame, dims=None, mass=None, mounted_on=None, **info) -> Part:
        if inst in self.placed:
            raise GeometryBuildError(f"{inst} reached twice while walking the netlist (cycle?)")
        c = self.comp(inst)
        part = Part(inst, kind, c.type, c.choice, frame, dict(dims or {}), mass, mounted_on, info)
        self.parts.append(part)
        self.placed[inst] = part
        return part

    def port(self, inst: str, port: str):
        return self.ports.get(inst, {}).get(port)

    def hub_dims(self, n: int) -> dict:
        return {"n": n, "diameter": mm(self.cat.hub(n).diameter_m)}

    def flange_dims(self) -> dict:
        flange = self.cat.flange
        return {"box": mm(flange.box_m), "od": mm(flange.od_m), "tube_od": mm(self.cat.tube.od_m)}

    # ---------------------------------------------------------------- structure
    def main_hub(self) -> None:
        hub = "MainHub_1"
        c = self.comp(hub)
        n = _hub_n(c.type)
        rot_deg = _float(self.nl, "Orient", "Z_ANGLE", _float(self.nl, "Fuselage_1", "BOTTOM_CONNECTOR_ROTATION", 0.0))
        a_sp = _float(self.nl, hub, "ANGHORZCONN", 360.0 / n if n > 2 else 180.0)
        centre = np.array(K.MAIN_HUB_CENTRE)

        def theta(j: int) -> float:
            if n == 2:
                return {1: 180.0, 2: 0.0}[j]
            return _connector_angle(j, a_sp)

        def direction(j: int) -> np.ndarray:
            az = math.radians(180.0 + rot_deg - theta(j))
            return np.array([math.cos(az), math.sin(az), 0.0])

        zdir = direction(3) if n > 2 else direction(2)
        self.emit(hub, "hub", Frame.make(centre, zdir, cross3(UP, zdir)), self.hub_dims(n))
        self.emit("Orient", "orient", Frame.identity()) if "Orient" in self.nl.by_instance else None
        for port, (other, oport) in sorted(self.ports.get(hub, {}).items()):
            m = _SIDE.match(port)
            if not m:
                continue
            d = direction(int(m.group(1)))
            self.follow(other, oport, centre + K.HUB_CONNECTOR_RADIUS * d, d, UP.copy(), hub)

    def follow(self, inst: str, port: str, p, d, x, parent: str) -> None:
        c = self.comp(inst)
        if c.type == "Tube":
            if port != "BaseConnection":
                raise GeometryBuildError(f"{inst} entered through {port}, expected BaseConnection")
            self.tube(inst, p, d, x, parent)
        elif c.type.startswith("Para_Hub_"):
            self.hub(inst, port, p, d, x, parent)
        elif c.type == "Flange":
            self.flange(inst, port, p, d, x, parent)
        elif c.type == "Wing":
            self.wing(inst, p, d, x, parent)
        else:
            raise GeometryBuildError(f"cannot place {inst} ({c.type}) at the end of {parent}")

    def tube(self, inst, p, d, x, parent) -> None:
        length = _float(self.nl, inst, "Length", 100.0)
        end_rot = _float(self.nl, inst, "END_ROT", 0.0)
        tube = self.cat.tube
        self.emit(inst, "tube", Frame.make(p, d, x), {"length": length, "od": mm(tube.od_m), "id": mm(tube.id_m)},
                  mounted_on=parent, end_rot=end_rot)
        e = p + length * d
        x_end = matmul(rot(d, -end_rot), x)
        nxt = self.port(inst, "EndConnection")
        if nxt is not None:
            self.follow(nxt[0], nxt[1], e, d, x_end, inst)

    def hub(self, inst, port, e, d, x, parent) -> None:
        n = _hub_n(self.comp(inst).type)
        a_sp = _float(self.nl, inst, "ANGHORZCONN", 360.0 / n if n > 2 else 180.0)
        m = _SIDE.match(port)
        if not m:
            raise GeometryBuildError(f"{inst} entered through {port}, expected a Side_Connector")
        phi_in = _connector_angle(int(m.group(1)), a_sp)
        centre = e + K.HUB_CONNECTOR_RADIUS * d
        axis = x

        def direction(j: int) -> np.ndarray:
            return matmul(rot(axis, _connector_angle(j, a_sp) - phi_in), -d)

        zdir = direction(2) if n == 2 else direction(3)
        self.emit(inst, "hub", Frame.make(centre, zdir, cross3(axis, zdir)),
                  self.hub_dims(n), mounted_on=parent, anghorzconn=a_sp)
        for p_name, (other, oport) in sorted(self.ports.get(inst, {}).items()):
            if p_name == port:
                continue
            ms = _SIDE.match(p_name)
            if ms:
                dj = direction(int(ms.group(1)))
                self.follow(other, oport, centre + K.HUB_CONNECTOR_RADIUS * dj, dj, axis.copy(), inst)
            elif p_name == "Top_Connector":
                ref = direction(2) if n == 2 else direction(3)
                self.placed[inst].info["has_top"] = True
                self.follow(other, oport, centre + K.HUB_CONNECTOR_RADIUS * axis, axis.copy(), -ref, inst)

    # ---------------------------------------------------------------- propulsion
    def flange(self, inst, port, e, d, x, parent) -> None:
        if port == "SideConnector":
            q = e - K.SIDE_FLANGE_BACK * d
            frame = Frame.make(q - K.SIDE_FLANGE_ORIGIN_DROP * x, d, cross3(x, d))
            self.emit(inst, "side_flange", frame, self.flange_dims(), mounted_on=parent, axis_point=q)
            base = q + K.SIDE_FLANGE_MOTOR_BASE * x
            thrust = x
            side = True
        elif port == "BottomConnector":
            frame = Frame.make(e - K.AXIAL_FLANGE_BACK * d, cross3(d, x), -x)
            self.emit(inst, "axial_flange", frame, self.flange_dims(), mounted_on=parent)
            base = e + K.AXIAL_FLANGE_MOTOR_BASE * d
            thrust = d
            side = False
        else:
            raise GeometryBuildError(f"{inst} entered through {port}, expected SideConnector or BottomConnector")
        nxt = self.port(inst, "TopConnector")
        if nxt is not None:
            self.motor(nxt[0], base, thrust, d, x, side, inst)

    def motor(self, inst, base, thrust, d, x, side, parent) -> None:
        c = self.comp(inst)
        spec = self.cat.motors[c.choice]
        length = mm(spec.length_m)
        m = base + length * thrust
        if side:
            frame = Frame.make(m, d, cross3(d, x))
        else:
            frame = Frame.make(m, cross3(d, x), x)
        dims = {"length": length, "can_diameter": mm(spec.can_diameter_m), "can_length": mm(spec.can_length_m),
                "total_length": mm(spec.total_length_m), "shaft_diameter": mm(spec.shaft_diameter_m)}
        self.emit(inst, "motor", frame, dims, spec.mass_kg, mounted_on=parent, thrust_axis=thrust.copy(), base=base)
        nxt = self.port(inst, "Prop_Connector")
        if nxt is None:
            return
        prop = nxt[0]
        pc = self.comp(prop)
        pspec = self.cat.propellers[pc.choice]
        hub_t, diameter = mm(pspec.hub_thickness_m), mm(pspec.diameter_m)
        origin = m + hub_t * thrust
        pframe = Frame.make(origin, -thrust, d if side else cross3(d, x))
        self.emit(prop, "propeller", pframe, {"diameter": diameter, "hub_thickness": hub_t},
                  pspec.mass_kg, mounted_on=inst, thrust_axis=thrust.copy())
        self.propulsors.append(Propulsor(
            inst, prop, c.choice, pc.choice, origin.copy(), thrust.copy(), m.copy(), diameter,
            int(_float(self.nl, prop, "Direction", 1.0)), int(_float(self.nl, prop, "Prop_type", 1.0))))

    # ---------------------------------------------------------------- wings
    def wing(self, inst, e, d, x, parent) -> None:
        nl = self.nl
        c = self.comp(inst)
        span = _float(nl, inst, "SPAN")
        c1 = _float(nl, inst, "CHORD_1")
        c2 = _float(nl, inst, "CHORD_2")
        tr = _float(nl, inst, "TUBE_ROTATION", 0.0)
        offset = _float(nl, inst, "TUBE_OFFSET", 0.0)
        naca = nl.property(inst, "NACA_Profile", "0012").zfill(4)
        thick = _float(nl, inst, "THICKNESS", float(naca[2:]))
        taper_offset = _float(nl, inst, "TAPER_OFFSET", 0.0)
        xw = matmul(rot(d, -tr), -x)
        if c.choice == "Wing_horiz_hole":
            zw = -d
            origin = e + span * d - 0.25 * (c1 + c2) / 2.0 * xw
        else:
            zw = cross3(d, xw)
            s = span - offset
            chord = c1 + (c2 - c1) * s / span
            t = thick / 100.0
            h = 5 * t * (0.2969 * 0.5 - 0.1260 * 0.25 - 0.3516 * 0.25**2 + 0.2843 * 0.25**3 - 0.1036 * 0.25**4) * chord
            yw = cross3(zw, xw)
            origin = e - 0.25 * chord * xw - s * zw + h * yw
        frame = Frame.make(origin, zw, xw)
        dims = {"span": span, "chord1": c1, "chord2": c2, "thickness_pct": thick, "taper_offset": taper_offset,
                "tube_offset": offset}
        servo = None
        sp = self.port(inst, "Wing_Servo_Connector")
        self.emit(inst, "wing", frame, dims, mounted_on=parent, naca=naca,
                  load=_float(nl, inst, "LOAD", 15.0), tube_end=e.copy())
        if sp is not None:
            servo = sp[0]
            self.servo(servo, frame, dims, inst)
        mid = frame.to_global([[0.25 * (c1 + c2) / 2.0, 0.0, span / 2.0]])[0]
        self.wings.append(WingInfo(inst, c.choice, mid, frame.y, frame.z, frame.x, span, c1, c2, naca,
                                   _float(nl, inst, "LOAD", 15.0), servo))

    def servo(self, inst, wframe: Frame, wdims, parent) -> None:
        """Servo inside the wing (Creo keeps it internal to the wing model): at mid span, 40 % chord."""
        c = self.comp(inst)
        spec = self.cat.servos[c.choice]
        span = wdims["span"]
        chord = (wdims["chord1"] + wdims["chord2"]) / 2.0
        origin = wframe.to_global([[0.44 * chord, -5.4, span / 2.0]])[0]
        size = (min(K.SERVO_SIZE[0], 0.3 * chord),
                min(K.SERVO_SIZE[1], 0.06 * chord * wdims["thickness_pct"] / 12.0 + 1.0),
                K.SERVO_SIZE[2])
        self.emit(inst, "servo", Frame.make(origin, wframe.z, -wframe.y),
                  {"length": size[0], "thickness": size[1], "height": size[2]},
                  spec.mass_kg, mounted_on=parent)

    # ---------------------------------------------------------------- body
    def body(self) -> None:
        nl = self.nl
        fus = "Fuselage_1"
        if fus in nl.by_instance:
            vert = _float(nl, fus, "VERT_DIAMETER")
            horz = _float(nl, fus, "HORZ_DIAMETER")
            length = _float(nl, fus, "FUSE_CYL_LENGTH")
            floor_h = _float(nl, fus, "FLOOR_HEIGHT")
            origin = np.array([0.0, 0.0, K.FUSELAGE_BOTTOM_Z - vert / 2.0])
            self.emit(fus, "fuselage", Frame.make(origin, [0, 0, 1], [1, 0, 0]),
                      {"length": length, "vert_diameter": vert, "horz_diameter": horz, "floor_height": floor_h,
                       "wall": mm(self.cat.fuselage.wall_thickness_m)}, mounted_on="MainHub_1")
            floor_z = K.FUSELAGE_BOTTOM_Z - floor_h
            for port, (other, oport) in sorted(self.ports.get(fus, {}).items()):
                m = re.match(r"FloorConnector(\d+)$", port)
                if not m:
                    continue
                k = int(m.group(1))
                dx = _float(nl, fus, f"FLOOR_CONNECTOR_{k}_DISP_LENGTH", 0.0)
                dy = _float(nl, fus, f"FLOOR_CONNECTOR_{k}_DISP_WIDTH", 0.0)
                origin = np.array([dx, dy, floor_z])
                oc = self.comp(other)
                if oc.type == "Battery":
                    bat = self.cat.batteries[oc.choice]
                    self.emit(other, "battery", Frame.make(origin, [-1, 0, 0], [0, 1, 0]),
                              {"length": mm(bat.length_m), "width": mm(bat.width_m), "thickness": mm(bat.thickness_m)},
                              bat.mass_kg, mounted_on=fus)
                elif oc.type == "Sensor":
                    sen = self.cat.sensors[oc.choice]
                    self.emit(other, "sensor", Frame.make(origin, [0, 0, -1], [-1, 0, 0]),
                              {"length": mm(sen.length_m), "width": mm(sen.width_m), "height": mm(sen.height_m)},
                              sen.mass_kg, mounted_on=fus)
        if "CargoCase" in nl.by_instance:
            # Creo's (symmetric) case and cargo frames are flipped about z on 6-arm hubs
            flip = -1.0 if self.comp("MainHub_1").type == "Para_Hub_6" else 1.0
            case = self.cat.cargo_case
            self.emit("CargoCase", "cargo_case", Frame.make(K.CARGO_CASE_ORIGIN, [0, 0, -1], [-flip, 0, 0]),
                      {"length": mm(case.length_m), "width": mm(case.width_m), "height": mm(case.height_m),
                       "rod_od": mm(case.od_m)}, case.mass_kg, mounted_on="MainHub_1")
        if "Cargo" in nl.by_instance:
            flip = -1.0 if self.comp("MainHub_1").type == "Para_Hub_6" else 1.0
            cargo = self.cat.cargo
            self.emit("Cargo", "cargo", Frame.make(K.CARGO_ORIGIN, [0, 0, 1], [flip, 0, 0]),
                      {"length": mm(cargo.length_m), "width": mm(cargo.width_m), "height": mm(cargo.height_m)},
                      _float(nl, "Cargo", "WEIGHT", cargo.mass_kg), mounted_on="CargoCase")


def place(design, catalog: Catalog | None = None) -> Assembly:
    """Place every part of a design.

    Parameters
    ----------
    design
        A :class:`~aircraftverse.design.netlist.Netlist` or a :class:`~aircraftverse.design.nodes.DesignTree`
        (compiled with ``compile_netlist`` first).
    catalog
        The component :class:`~aircraftverse.catalog.Catalog` (default ``Catalog.load()``).

    Returns
    -------
    Assembly
        Parts with the Creo frames (mm, z down), propulsors and wings.

    Raises
    ------
    GeometryBuildError
        Missing parameter or a netlist that cannot be walked.
    CatalogError
        A component choice the catalog does not know (:class:`~aircraftverse.catalog.UnknownComponentError`).
    """
    catalog = Catalog.load() if catalog is None else catalog
    netlist = design if isinstance(design, Netlist) else compile_netlist(design, catalog)
    w = _Walker(netlist, catalog)
    w.main_hub()
    w.body()
    for comp in netlist.components:  # parts with no geometry of their own
        if comp.instance not in w.placed and comp.type == "BatteryController":
            w.emit(comp.instance, "battery_controller", Frame.identity(), mass=0.0)
    missing = [c.instance for c in netlist.components if c.instance not in w.placed]
    if missing:
        raise GeometryBuildError(f"parts not reachable from MainHub_1: {', '.join(missing[:8])}")
    contacts = set()
    for conn in netlist.connections:
        if conn.from_ci in w.placed and conn.to_ci in w.placed and conn.from_ci != conn.to_ci:
            contacts.add(frozenset((conn.from_ci, conn.to_ci)))
    for p in w.parts:
        if p.mounted_on is not None:
            contacts.add(frozenset((p.name, p.mounted_on)))
    return Assembly(netlist.name, w.parts, w.propulsors, w.wings, contacts)

