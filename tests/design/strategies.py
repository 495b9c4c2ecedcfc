"""Hypothesis strategies for random design trees (any hub, any segment, within the grammar)."""

from __future__ import annotations

from hypothesis import strategies as st

from aircraftverse.design import nodes as n

MOTORS = ("t_motor_AT3530KV580", "kde_direct_KDE700XF_455_G3", "t_motor_U7_V2.0KV490")
PROPS = ("apc_propellers_18x8", "apc_propellers_16x6E", "apc_propellers_17x7E")
BATTERIES = ("TurnigyGraphene2200mAh3S75C", "TurnigyGraphene5000mAh4S75C")
SERVOS = ("Hitec_HS_82MG",)
NACA = ("0012", "4521", "2412")

length = st.floats(50, 500, allow_nan=False)
angle = st.floats(-135, 135, allow_nan=False)
opening = st.floats(45, 180, allow_nan=False)

motor = st.builds(n.Motor, st.sampled_from(MOTORS))
prop = st.builds(n.Prop, st.sampled_from(PROPS))
flange = st.builds(n.FlangeWithSide, st.floats(-50, 50), st.floats(0, 360))
wing = st.builds(
    n.Wing, st.sampled_from(("Wing_vert_hole", "Wing_horiz_hole")), st.sampled_from(NACA),
    st.floats(200, 2000), st.floats(100, 500), st.floats(50, 200), st.booleans(),
    st.floats(0.1, 1.0), st.floats(0.1, 1.0), st.floats(100, 1000), st.floats(10, 90), st.floats(220, 320),
)
servo = st.builds(n.Servo, st.sampled_from(SERVOS))

terminals = st.one_of(
    st.builds(n.PropArm, length, motor, prop, flange),
    st.builds(n.AngledPropArm, length, motor, prop),
    st.builds(n.WingArm, length, wing, servo),
    st.builds(n.AngledWingArm, length, st.floats(50, 200), wing, servo),
)


def _recursive(child):
    return st.one_of(
        st.builds(n.BendSegment, angle, length, child),
        st.builds(n.DoubleBendSegment, angle, length, length, child),
        st.builds(n.SidewaysBendSegment, angle, length, child),
        st.builds(n.SidewaysBendWithTopSegment, angle, length, child, child),
        st.builds(n.CrossSegment, length, child, child),
        st.builds(n.BranchSegment_Sym, length, opening, child),
        st.builds(n.BranchSegment_Asym, length, opening, child, child),
        st.builds(n.BranchWithTopSegment_Sym, length, opening, child, child),
        st.builds(n.BranchWithTopSegment_Asym, length, opening, child, child, child),
        st.builds(n.RotatedArmSegment, length, st.floats(0, 360), child),
    )


segments = st.recursive(terminals, _recursive, max_leaves=6)


@st.composite
def hubs(draw):
    cls = draw(st.sampled_from(list(n.HUB_TYPES.values())))
    values = {}
    for spec in cls.FIELDS:
        values[spec.name] = draw(opening) if spec.kind == "float" else draw(segments)
    return cls(**values)


@st.composite
def fuselages(draw):
    dual = draw(st.booleans())
    fcls = n.DualBatteryFuselage if dual else n.SingleBatteryFuselage
    vals = {}
    for spec in fcls.FIELDS:
        vals[spec.name] = draw(st.floats(50, 200) if spec.name in ("length", "vertDiameter", "horzDiameter")
                               else st.floats(-100, 100))
    vals["floorHeight"] = draw(st.floats(0, vals["vertDiameter"] / 2))
    gcls = n.DualBatteryFuselageWithComponents if dual else n.SingleBatteryFuselageWithComponents
    return gcls(n.Battery(draw(st.sampled_from(BATTERIES))), fcls(**vals))


trees = st.builds(
    n.DesignTree, st.just(n.GENERATOR_VERSION),
    st.from_regex(r"design_[0-9]{1,5}_[0-9a-f]{8}", fullmatch=True), hubs(), fuselages(),
)
