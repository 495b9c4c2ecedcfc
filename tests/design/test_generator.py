"""Generator API: determinism by (seed, k), naming, configuration, extension points, CLI."""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

from aircraftverse.catalog import Catalog
from aircraftverse.cli import main
from aircraftverse.design import nodes as n
from aircraftverse.design.gen_random import (
    Categorical,
    Constant,
    RandomStream,
    Uniform,
    UniformChoice,
    categorical_pick,
)
from aircraftverse.design.generator import (
    CENTER,
    DEFAULT_CONFIG,
    GENERAL,
    ComponentChoices,
    GenerationError,
    Generator,
    design_name,
    raw_trees,
)
from aircraftverse.design.sequence import from_sequence
from aircraftverse.design.tree_io import dumps_tree, load_tree
from aircraftverse.design.validate import count_parts, validate

NAME = re.compile(r"design_(\d+)_([0-9a-f]{32})")


@pytest.fixture(scope="module")
def catalog():
    return Catalog.load()


@pytest.fixture(scope="module")
def gen(catalog):
    return Generator(catalog=catalog)


# ------------------------------------------------------------------ determinism and names


def test_same_seed_and_k_give_identical_bytes(gen, catalog):
    a = [dumps_tree(gen.design(11, k)) for k in range(1, 30)]
    b = [dumps_tree(Generator(catalog=catalog).design(11, k)) for k in range(1, 30)]
    assert a == b


def test_design_independent_of_order_and_count(gen):
    forward = list(gen.designs(5, 20))
    backward = [gen.design(5, k) for k in range(20, 0, -1)][::-1]
    assert forward == backward
    assert list(gen.designs(5, 5, start=8)) == forward[7:12]


def test_seeds_and_indices_differ(gen):
    trees = {dumps_tree(gen.design(s, k)) for s in range(3) for k in range(1, 6)}
    assert len(trees) == 15


def test_names(gen):
    names = [gen.design(3, k).name for k in range(1, 50)]
    for k, name in enumerate(names, start=1):
        m = NAME.fullmatch(name)
        assert m and int(m.group(1)) == k, name
        assert m.group(2)[12] == "4" and m.group(2)[16] in "89ab", f"{name} is not formatted as a uuid4"
        assert name == design_name(3, k)
    assert len(set(names)) == len(names)
    assert design_name(3, 1) != design_name(4, 1)


def test_rejection_keeps_name_and_is_deterministic(gen):
    for k in range(1, 200):
        d = gen.draw(9, k)
        if d.attempts > 1:
            assert d.tree.name == design_name(9, k)
            assert gen.draw(9, k) == d
            break
    else:  # pragma: no cover - about 14 % of draws are rejected
        pytest.fail("no rejected draw among 199 designs")


@pytest.mark.parametrize("bad", [-1, 1.5, "3", True])
def test_bad_seed(gen, bad):
    with pytest.raises(ValueError, match="non-negative integer"):
        gen.design(bad, 1)


# ------------------------------------------------------------------ options


def test_limits_are_configurable(catalog):
    g = Generator(DEFAULT_CONFIG.with_limits(min_props=4, max_props=6, max_wings=2), catalog)
    for d in (g.draw(1, k) for k in range(1, 300)):
        c = count_parts(d.tree)
        assert 4 <= c.propellers <= 6 and c.wings <= 2, d.tree.name


def test_impossible_limits_raise(catalog):
    g = Generator(dataclasses.replace(DEFAULT_CONFIG, min_props=200, max_props=200, max_attempts=50), catalog)
    with pytest.raises(GenerationError, match="after 50 draws"):
        g.design(0, 1)


def test_sizing_can_be_turned_off(catalog):
    g = Generator(dataclasses.replace(DEFAULT_CONFIG, size_fuselage=False), catalog)
    sized = Generator(catalog=catalog)
    for k in range(1, 100):
        raw, s = g.design(2, k), sized.design(2, k)
        assert raw.hub == s.hub and raw.name == s.name  # same random stream, only the fuselage differs
        f = raw.fuselageWithComponents.fuselage
        assert 50 <= f.length < 200 and 120 <= f.horzDiameter < 200 and f.floorHeight <= f.vertDiameter / 2
        assert s == sized.size(raw)


def test_mark_sized_name(catalog):
    g = Generator(dataclasses.replace(DEFAULT_CONFIG, mark_sized_name=True), catalog)
    t = g.design(0, 3)
    suffix = "_dw" if t.fuselageWithComponents.node_type.startswith("Dual") else "_s"
    assert t.name == design_name(0, 3) + suffix


def test_compile_in_the_loop(gen):
    d = gen.draw(0, 1, compile=True)
    assert d.netlist is not None and d.netlist.count("Propeller") == count_parts(d.tree).propellers
    assert gen.draw(0, 1).tree == d.tree


def test_sequence_round_trip_of_generated_designs(gen):
    from aircraftverse.design.sequence import to_sequence

    for d in gen.designs(12, 40):
        assert from_sequence(to_sequence(d)) == d


# ------------------------------------------------------------------ extension points


def test_restrict_hub_types(catalog):
    g = Generator(DEFAULT_CONFIG.with_hub_types("ConnectedHub4_Sym", "ConnectedHub6_Sym"), catalog)
    assert {g.design(0, k).hub.node_type for k in range(1, 100)} == {"ConnectedHub4_Sym", "ConnectedHub6_Sym"}


def test_non_generated_hub_can_be_enabled(catalog):
    g = Generator(DEFAULT_CONFIG.with_hub_types("ConnectedHub5_2_2_1", "ConnectedHub2_Sym_Long"), catalog)
    for k in range(1, 60):
        t = g.design(0, k)
        assert not validate(t, catalog), t.name
        # the F/B field of 2_Sym_Long is a centre field: wings only in pairs (Cross sides)
        assert count_parts(t).wings % 2 == 0, t.name


def test_change_a_parameter(catalog):
    g = Generator(DEFAULT_CONFIG.with_parameters({"Wing.span": Constant(777.0), "armLength": Uniform(60.0, 61.0)}),
                  catalog)
    for t in raw_trees(g, 0, 300):
        for seg in n.iter_segments(t):
            if hasattr(seg, "wing"):
                assert seg.wing.span == 777.0
            if hasattr(seg, "armLength"):
                assert 60.0 <= seg.armLength < 61.0


def test_change_a_probability(catalog):
    g = Generator(DEFAULT_CONFIG.with_segment("general", p_terminal=1.0).with_segment("center", p_terminal=1.0),
                  catalog)
    for t in raw_trees(g, 0, 300):
        assert all(s.node_type in n.TERMINAL_SEGMENT_TYPES for s in n.iter_segments(t))


def test_custom_segment_generator(catalog):
    calls = []

    def prop_or_bend(ctx):
        """Depth-limited: a bend with a PropArm below it, never deeper than 2."""
        calls.append(ctx.depth)
        if ctx.depth >= 2 or ctx.stream.random() < 0.5:
            return ctx.node("PropArm")
        seg = ctx.node("BendSegment", "general")
        return dataclasses.replace(seg, angle=-45.0)

    cfg = DEFAULT_CONFIG.with_segment_generators(general=prop_or_bend).with_hub_types("ConnectedHub4_Sym")
    g = Generator(cfg, catalog)
    trees = [g.design(0, k) for k in range(1, 50)]
    kinds = {s.node_type for t in trees for s in n.iter_segments(t)}
    assert kinds == {"PropArm", "BendSegment"} and max(calls) == 2
    assert all(s.angle == -45.0 for t in trees for s in n.iter_segments(t) if s.node_type == "BendSegment")
    assert trees == [g.design(0, k) for k in range(1, 50)]  # custom generators stay deterministic


def test_context_param(catalog):
    def fixed_pair_arm(ctx):
        prop, motor = ctx.param("prop_motor_pair")
        length = ctx.param("armLength")
        return n.AngledPropArm(length, n.Motor(motor), n.Prop(prop))

    g = Generator(DEFAULT_CONFIG.with_segment_generators(general=fixed_pair_arm, center=fixed_pair_arm), catalog)
    pairs = {(r.propeller, r.motor) for r in catalog.prop_motor_pairs}
    for k in range(1, 30):
        for seg in n.iter_segments(g.design(0, k)):
            assert seg.node_type == "AngledPropArm" and 50 <= seg.armLength < 500
            assert (seg.prop.propType, seg.motor.motorType) in pairs


def test_extra_named_generator(catalog):
    def wing_only(ctx):
        return ctx.node("WingArm")

    def cross_then_props(ctx):
        if ctx.depth == 1:
            return ctx.node("CrossSegment", "general", sideSegment="wings")
        return ctx.node("PropArm")

    cfg = DEFAULT_CONFIG.with_segment_generators(general=cross_then_props, wings=wing_only)
    g = Generator(cfg.with_hub_types("ConnectedHub4_Sym"), catalog)
    for k in range(1, 20):
        t = g.design(0, k)
        cross = t.hub.mainSegment
        assert (cross.node_type, cross.sideSegment.node_type, cross.centerSegment.node_type) == (
            "CrossSegment", "WingArm", "PropArm")
        assert (count_parts(t).propellers, count_parts(t).wings) == (4, 8)


def test_runaway_recursion_is_rejected(catalog):
    cfg = dataclasses.replace(DEFAULT_CONFIG.with_segment("general", p_terminal=0.0)
                              .with_segment("center", p_terminal=0.0),
                              max_attempts=3)
    g = Generator(cfg, catalog)
    with pytest.raises(GenerationError, match="max_depth"):
        g.draw_tree(np.random.default_rng(0))
    with pytest.raises(GenerationError, match="after 3 draws"):
        g.design(0, 1)


def test_config_validation():
    with pytest.raises(ValueError, match="unknown hub type 'ConnectedHub7'"):
        DEFAULT_CONFIG.with_hub_types("ConnectedHub7")
    with pytest.raises(ValueError, match="p_terminal"):
        DEFAULT_CONFIG.with_segment("general", p_terminal=1.5)
    with pytest.raises(ValueError, match="unknown segment type 'Propeller'"):
        DEFAULT_CONFIG.with_segment("general", terminals=((1.0, "Propeller"),))
    with pytest.raises(ValueError, match=r"\['wings'\] are referenced but not defined"):
        DEFAULT_CONFIG.with_segment("general", children="wings")
    with pytest.raises(ValueError, match="min_props <= max_props"):
        DEFAULT_CONFIG.with_limits(min_props=5, max_props=2)
    with pytest.warns(UserWarning, match="unknown generator parameter key 'Wing.spam'"):
        DEFAULT_CONFIG.with_parameters({"Wing.spam": Constant(1.0)})
    with pytest.raises(TypeError, match="not a GrammarSegmentGenerator"):
        DEFAULT_CONFIG.with_segment_generators(general=lambda ctx: None).with_segment("general", p_terminal=0.5)


def test_default_tables_match_spec():
    assert DEFAULT_CONFIG.hub_types == n.GENERATED_HUB_TYPES and len(n.GENERATED_HUB_TYPES) == 10
    assert GENERAL.effective_terminal_probabilities() == {
        "PropArm": 0.5, "AngledPropArm": 0.2, "AngledWingArm": 0.2, "WingArm": pytest.approx(0.1)}
    assert CENTER.effective_terminal_probabilities() == {"PropArm": 0.2, "AngledPropArm": 0.8}
    for h in n.GENERATED_HUB_TYPES:
        centre = {f for f, s in DEFAULT_CONFIG.sources_of(h).items() if s == "center"}
        assert centre == set(n.HUB_TYPES[h].CENTER_FIELDS), h


def test_components_from_catalog(catalog):
    c = ComponentChoices.from_catalog(catalog)
    assert len(c.prop_motor_pairs) == 906 and len(c.batteries) == 56 and len(c.servos) == 27
    assert len(c.naca_profiles) == 68 and set(c.wing_types) == {"Wing_vert_hole", "Wing_horiz_hole"}
    with pytest.raises(ValueError, match="servos is empty"):
        dataclasses.replace(c, servos=())


def test_restricted_components(catalog):
    c = dataclasses.replace(ComponentChoices.from_catalog(catalog), batteries=("TurnigyGraphene5000mAh6S75C",))
    g = Generator(components=c)
    assert {g.design(0, k).fuselageWithComponents.battery.batteryType for k in range(1, 30)} == {
        "TurnigyGraphene5000mAh6S75C"}


# ------------------------------------------------------------------ random primitives


def test_categorical_last_option_takes_remaining_mass():
    s = RandomStream(np.random.default_rng(0))
    picks = [categorical_pick(s, [(0.2, "a"), (0.5, "b")]) for _ in range(20000)]
    assert abs(picks.count("a") / 20000 - 0.2) < 0.015
    c = Categorical(((0.2, "a"), (0.5, "b")))
    assert c.effective_probabilities() == (0.2, 0.8)
    assert Categorical(((0.7, 1.0), (0.6, 2.0), (0.1, 3.0))).effective_probabilities() == pytest.approx((0.7, 0.3, 0.0))


def test_stream_is_block_size_independent():
    a = RandomStream(np.random.default_rng(5), block=7)
    b = RandomStream(np.random.default_rng(5), block=64)
    assert [a.random() for _ in range(100)] == [b.random() for _ in range(100)]


def test_distribution_supports():
    assert Uniform(1.0, 2.0).support() == (1.0, 2.0)
    assert UniformChoice((3.0, 1.0)).support() == (1.0, 3.0)
    bend = Categorical(((0.7, -90.0), (0.3, Uniform(-135.0, 135.0))))
    assert bend.support() == (-135.0, 135.0)
    with pytest.raises(ValueError, match="low <= high"):
        Uniform(2.0, 1.0)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        Categorical(((1.5, 0.0),))


# ------------------------------------------------------------------ CLI


def test_cli_generate_writes_folders_and_resumes(tmp_path, capsys, catalog):
    out = tmp_path / "out"
    assert main(["generate", "-n", "6", "--seed", "3", "--out", str(out), "--no-progress"]) == 0
    folders = sorted(p.name for p in out.iterdir())
    assert folders == ["design_1", "design_2", "design_3", "design_4", "design_5", "design_6", "generator.json"]
    gen = Generator(catalog=catalog)
    for k in range(1, 7):
        tree = load_tree(out / f"design_{k}" / "design_tree.json")
        assert tree == gen.design(3, k)
        seq = json.loads((out / f"design_{k}" / "design_seq.json").read_text())
        assert from_sequence(seq) == tree
        low = json.loads((out / f"design_{k}" / "design_low_level.json").read_text())
        assert sum(c["component_type"] == "Propeller" for c in low["components"]) == count_parts(tree).propellers
    before = {p: p.read_bytes() for p in out.rglob("*.json")}
    capsys.readouterr()
    # resume: remove one folder, rerun with more designs → same bytes, one regenerated, two new
    import shutil

    shutil.rmtree(out / "design_4")
    assert main(["generate", "-n", "8", "--seed", "3", "--out", str(out), "--no-progress"]) == 0
    assert "wrote 3 designs" in capsys.readouterr().out
    assert all(p.read_bytes() == b for p, b in before.items())
    assert not [p for p in out.iterdir() if p.name.startswith(".")], "temporary folders left behind"


def test_cli_generate_options_and_errors(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["generate", "-n", "4", "--seed", "1", "--out", str(out), "--hubs", "4_Sym", "ConnectedHub6_Sym",
                 "--max-props", "6", "--no-sizing", "--no-progress"]) == 0
    for k in range(1, 5):
        t = load_tree(out / f"design_{k}" / "design_tree.json")
        assert t.hub.node_type in ("ConnectedHub4_Sym", "ConnectedHub6_Sym") and count_parts(t).propellers <= 6
    capsys.readouterr()
    assert main(["generate", "-n", "2", "--seed", "2", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "generator.json" in err and "seed" in err and err.count("\n") == 1
    assert main(["generate", "-n", "2", "--out", str(tmp_path / "x"), "--hubs", "7_Sym"]) == 2
    assert "unknown hub type '7_Sym'" in capsys.readouterr().err
    assert main(["generate", "-n", "2", "--out", str(tmp_path / "y"), "--min-props", "9", "--max-props", "3"]) == 2
    assert "min_props <= max_props" in capsys.readouterr().err
