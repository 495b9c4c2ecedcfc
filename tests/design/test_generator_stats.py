"""Statistical tests of the generator against the distributions of spec §2.7 (fixed seeds).

Every check below turns into a p-value and passes when p > ALPHA = 0.001 (per check; the seeds are
fixed, so each outcome is deterministic). The expected probabilities are written here from the
spec, independently of the generator's own tables, and the trees are analysed by walking them (a
segment's generator, G or C, is inferred from where it hangs), not from the generator's internals.

* Distribution checks use 20,000 *raw* draws (no rejection, no sizing): rejection changes the
  distribution of accepted designs (e.g. 6-arm hubs exceed 16 propellers more often), so the
  specified probabilities hold for the raw generator only.
* Validity and limit checks use 20,000 *accepted* designs (rejection + fuselage sizing).
* Power checks: the same statistics computed on deliberately wrong generators (a changed
  probability, normalised instead of last-takes-the-rest weights, a CrossSegment side drawn from
  the wrong generator, non-uniform hubs) must reject at the same ALPHA, showing the tests can fail.

Binomial checks pool all decisions of one kind over all trees; each decision is an independent
draw with the specified probability, so the exact binomial test is (asymptotically) valid even
though the number of decisions per tree is random.
"""

from __future__ import annotations

import dataclasses
from collections import Counter, defaultdict

import numpy as np
import pytest
from scipy import stats

from aircraftverse.catalog import Catalog
from aircraftverse.design import nodes as n
from aircraftverse.design.generator import DEFAULT_CONFIG, GrammarSegmentGenerator, Generator, raw_trees
from aircraftverse.design.sizing import size_tree
from aircraftverse.design.validate import count_parts, validate

pytestmark = pytest.mark.slow  # statistical tests on large generator samples (left out of make test-fast)

ALPHA = 1e-3
N_SAMPLES = 20_000
N_POWER = 5_000
SEED_RAW = 20230601
SEED_ACCEPTED = 4242

# ------------------------------------------------------------------ the spec, written independently
HUBS_10 = (
    "ConnectedHub2_Sym_Wide", "ConnectedHub3_2_1", "ConnectedHub4_Sym", "ConnectedHub4_Sym_Aligned",
    "ConnectedHub4_2_2", "ConnectedHub4_1_2_1", "ConnectedHub6_Sym", "ConnectedHub6_Sym_Aligned",
    "ConnectedHub6_2_2_2", "ConnectedHub6_1_2_2_1",
)
CENTRE_FIELDS = {
    "ConnectedHub3_2_1": {"centerSegment"},
    "ConnectedHub4_Sym_Aligned": {"mainSegment"},
    "ConnectedHub6_Sym_Aligned": {"mainSegment"},
    "ConnectedHub4_1_2_1": {"frontSegment", "rearSegment"},
    "ConnectedHub6_1_2_2_1": {"frontCenterSegment", "rearCenterSegment"},
}
P_TERMINAL = 0.7
TERMINAL = {
    "G": {"PropArm": 0.5, "AngledPropArm": 0.2, "AngledWingArm": 0.2, "WingArm": 0.1},
    "C": {"PropArm": 0.2, "AngledPropArm": 0.8},  # written 0.2/0.5: the last takes the remaining mass
}
RECURSIVE = {
    "G": ("BendSegment", "DoubleBendSegment", "SidewaysBendSegment", "SidewaysBendWithTopSegment",
          "BranchSegment_Sym", "BranchWithTopSegment_Sym", "CrossSegment", "BranchSegment_Asym",
          "BranchWithTopSegment_Asym"),
    "C": ("CrossSegment", "BendSegment", "DoubleBendSegment", "BranchSegment_Sym", "BranchWithTopSegment_Sym"),
}
# the CrossSegment side comes from the *other* generator (the original passes !center)
OTHER = {"G": "C", "C": "G"}

BEND_TYPES = ("BendSegment", "DoubleBendSegment", "SidewaysBendSegment", "SidewaysBendWithTopSegment")
BRANCH_TYPES = ("BranchSegment_Sym", "BranchSegment_Asym", "BranchWithTopSegment_Sym",
                "BranchWithTopSegment_Asym", "ConnectedHub3_2_1")
UNIFORM_FIELDS = {  # (class or "*", field) → U[lo, hi)
    ("*", "armLength"): (50.0, 500.0),
    ("*", "arm1Length"): (50.0, 500.0),
    ("DoubleBendSegment", "arm2Length"): (50.0, 500.0),
    ("AngledWingArm", "arm2Length"): (50.0, 200.0),
    ("FlangeWithSide", "offset"): (-50.0, 50.0),
    ("Wing", "span"): (200.0, 2000.0),
    ("Wing", "chordInner"): (100.0, 500.0),
    ("Wing", "chordOuter"): (50.0, 200.0),
    ("Wing", "aileronBias"): (0.1, 1.0),
    ("Wing", "flapBias"): (0.1, 1.0),
    ("Wing", "load"): (100.0, 1000.0),
    ("Wing", "tubeOffset"): (10.0, 90.0),
    ("*", "length"): (50.0, 200.0),
    ("*", "vertDiameter"): (50.0, 200.0),
    ("*", "horzDiameter"): (120.0, 200.0),
    ("*", "batteryX"): (-100.0, 100.0),
    ("*", "battery1X"): (-100.0, 100.0),
    ("*", "battery2X"): (-100.0, 100.0),
}


# ------------------------------------------------------------------ analysis of trees


def _segments(seg, source):
    """(source, segment) for a segment and its descendants, each distinct field once."""
    yield source, seg
    for f in seg.CHILD_FIELDS:
        child_source = OTHER[source] if (seg.node_type, f) == ("CrossSegment", "sideSegment") else source
        yield from _segments(getattr(seg, f), child_source)


def decisions(tree):
    """(G|C, node_type) of every segment draw of a tree."""
    hub = tree.hub
    centre = CENTRE_FIELDS.get(hub.node_type, set())
    for f in hub.child_fields():
        for source, seg in _segments(getattr(hub, f), "C" if f in centre else "G"):
            yield source, seg.node_type


def scalars(node, out):
    """Collect ``(class, field) → [values]`` of every scalar field below ``node``."""
    cls = type(node).__name__
    for spec in node.FIELDS:
        v = getattr(node, spec.name)
        if spec.kind in ("float", "str", "bool"):
            out[(cls, spec.name)].append(v)
        else:
            scalars(v, out)


class Summary:
    """Everything the checks need from a list of trees."""

    def __init__(self, trees):
        self.n = len(trees)
        self.hubs = Counter(t.hub.node_type for t in trees)
        self.fuselages = Counter(t.fuselageWithComponents.node_type for t in trees)
        self.decisions = {"G": Counter(), "C": Counter()}
        self.values = defaultdict(list)
        for t in trees:
            for source, node_type in decisions(t):
                self.decisions[source][node_type] += 1
            scalars(t, self.values)
        self.pairs = Counter()
        for t in trees:
            for seg in n.iter_segments(t):
                if seg.node_type in ("PropArm", "AngledPropArm"):
                    self.pairs[(seg.prop.propType, seg.motor.motorType)] += 1

    def field(self, cls, name):
        if cls == "*":
            return np.array([v for (c, f), vs in self.values.items() if f == name for v in vs], dtype=float)
        return np.array(self.values[(cls, name)], dtype=float)

    def fields(self, classes, name):
        return np.concatenate([self.field(c, name) for c in classes])


# ------------------------------------------------------------------ the checks (p-values)


def p_binom(k, n_, p):
    return stats.binomtest(int(k), int(n_), p).pvalue


def p_chi2(counts, probs):
    counts = np.asarray(counts, dtype=float)
    probs = np.asarray(probs, dtype=float)
    assert counts.sum() > 0
    return stats.chisquare(counts, probs / probs.sum() * counts.sum()).pvalue


def check_hubs(s: Summary, hubs=HUBS_10):
    assert set(s.hubs) <= set(hubs), f"unexpected hub types {set(s.hubs) - set(hubs)}"
    return p_chi2([s.hubs[h] for h in hubs], [1.0] * len(hubs))


def check_terminal_fraction(s: Summary, source):
    d = s.decisions[source]
    terminal = sum(d[t] for t in TERMINAL[source])
    return p_binom(terminal, sum(d.values()), P_TERMINAL)


def check_terminal_types(s: Summary, source):
    d = s.decisions[source]
    allowed = set(TERMINAL[source]) | set(RECURSIVE[source])
    if set(d) - allowed:  # a type this generator can never produce: certain failure
        return 0.0
    types = list(TERMINAL[source])
    return p_chi2([d[t] for t in types], [TERMINAL[source][t] for t in types])


def check_recursive_types(s: Summary, source):
    d = s.decisions[source]
    return p_chi2([d[t] for t in RECURSIVE[source]], [1.0] * len(RECURSIVE[source]))


def check_atoms(values, atoms: dict, lo_hi):
    """Chi-square of {each atom, continuous part} and KS of the continuous part against U(lo, hi)."""
    values = np.asarray(values, dtype=float)
    is_atom = np.zeros(values.shape, bool)
    counts, probs = [], []
    for a, p in atoms.items():
        hit = values == a
        is_atom |= hit
        counts.append(hit.sum())
        probs.append(p)
    counts.append((~is_atom).sum())
    probs.append(1.0 - sum(probs))
    lo, hi = lo_hi
    cont = values[~is_atom]
    p_ks = stats.kstest(cont, stats.uniform(lo, hi - lo).cdf).pvalue if len(cont) else 1.0
    return min(p_chi2(counts, probs), p_ks)


def check_uniform(values, lo, hi):
    return stats.kstest(values, stats.uniform(lo, hi - lo).cdf).pvalue


# ------------------------------------------------------------------ fixtures


@pytest.fixture(scope="module")
def catalog():
    return Catalog.load()


@pytest.fixture(scope="module")
def generator(catalog):
    return Generator(catalog=catalog)


@pytest.fixture(scope="module")
def raw(generator):
    return Summary(list(raw_trees(generator, SEED_RAW, N_SAMPLES)))


@pytest.fixture(scope="module")
def accepted(generator):
    return [generator.draw(SEED_ACCEPTED, k) for k in range(1, N_SAMPLES + 1)]


def _raw_summary(config, catalog, n_trees=N_POWER, seed=7):
    return Summary(list(raw_trees(Generator(config, catalog), seed, n_trees)))


# ------------------------------------------------------------------ distribution tests (raw generator)


@pytest.mark.slow  # large generator samples
def test_sample_sizes(raw, accepted):
    assert raw.n >= 20_000 and len(accepted) >= 20_000
    assert sum(raw.decisions["G"].values()) > 40_000 and sum(raw.decisions["C"].values()) > 10_000


def test_hub_types_uniform(raw):
    p = check_hubs(raw)
    assert p > ALPHA, f"hub counts {dict(raw.hubs)} not uniform over the 10 types (chi-square p={p:.2e})"


def test_fuselage_types_uniform(raw):
    single = raw.fuselages["SingleBatteryFuselageWithComponents"]
    assert set(raw.fuselages) == set(n.FUSELAGE_TYPES)
    assert p_binom(single, raw.n, 0.5) > ALPHA


@pytest.mark.parametrize("source", ["G", "C"])
def test_terminal_vs_recursive(raw, source):
    p = check_terminal_fraction(raw, source)
    d = raw.decisions[source]
    frac = sum(d[t] for t in TERMINAL[source]) / sum(d.values())
    assert p > ALPHA, f"{source}: terminal fraction {frac:.4f}, expected {P_TERMINAL} (binomial p={p:.2e})"


@pytest.mark.parametrize("source", ["G", "C"])
def test_terminal_types(raw, source):
    p = check_terminal_types(raw, source)
    assert p > ALPHA, f"{source}: terminal types {dict(raw.decisions[source])} vs {TERMINAL[source]} (p={p:.2e})"


def test_centre_terminal_weights_take_remaining_mass(raw):
    d = raw.decisions["C"]
    k, n_ = d["PropArm"], d["PropArm"] + d["AngledPropArm"]
    assert p_binom(k, n_, 0.2) > ALPHA, f"C PropArm share {k / n_:.4f}, expected 0.2 (of terminals)"
    assert d["WingArm"] == d["AngledWingArm"] == 0, "the centre generator never makes wings"


@pytest.mark.parametrize("source", ["G", "C"])
def test_recursive_types_uniform(raw, source):
    p = check_recursive_types(raw, source)
    assert p > ALPHA, f"{source}: recursive types {dict(raw.decisions[source])} not uniform (p={p:.2e})"


def test_bend_angles(raw):
    p = check_atoms(raw.fields(BEND_TYPES, "angle"), {-90.0: 0.7}, (-135.0, 135.0))
    assert p > ALPHA, f"bend angles: 0.7 → −90, 0.3 → U(−135, 135) rejected (p={p:.2e})"


def test_branch_and_hub3_angles(raw):
    p = check_atoms(raw.fields(BRANCH_TYPES, "angle"), {120.0: 0.4, 180.0: 0.4}, (45.0, 180.0))
    assert p > ALPHA, f"branch angles: 0.4 → 120, 0.4 → 180, 0.2 → U(45, 180) rejected (p={p:.2e})"


def test_flange_angle(raw):
    atoms = {0.0: 0.7, 90.0: 0.2 / 3, 180.0: 0.2 / 3, 270.0: 0.2 / 3}
    p = check_atoms(raw.field("FlangeWithSide", "angle"), atoms, (0.0, 360.0))
    assert p > ALPHA, f"flange angle: 0.7 → 0, 0.2 → {{90, 180, 270}}, 0.1 → U(0, 360) rejected (p={p:.2e})"


def test_tube_rotation(raw):
    p = check_atoms(raw.field("Wing", "tubeRot"), {270.0: 0.5}, (220.0, 320.0))
    assert p > ALPHA, f"tubeRot: 0.5 → 270, 0.5 → U(220, 320) rejected (p={p:.2e})"


@pytest.mark.parametrize("key", sorted(UNIFORM_FIELDS), ids=lambda k: ".".join(k))
def test_uniform_parameters(raw, key):
    lo, hi = UNIFORM_FIELDS[key]
    values = raw.field(*key)
    assert len(values) > 1000, key
    assert values.min() >= lo and values.max() < hi, f"{key}: range [{values.min()}, {values.max()}] ⊄ [{lo}, {hi})"
    p = check_uniform(values, lo, hi)
    assert p > ALPHA, f"{key}: not U({lo}, {hi}) (KS p={p:.2e})"


def test_floor_height_is_clamped_uniform(raw):
    floor = raw.field("*", "floorHeight")
    vert = raw.field("*", "vertDiameter")
    assert np.all(floor <= vert / 2) and np.all(floor >= 10.0)
    clamped = floor == vert / 2
    # P(U(10, 100) > V/2) with V ~ U(50, 200): E[(100 − V/2) / 90] = 37.5 / 90
    assert p_binom(clamped.sum(), len(floor), 37.5 / 90) > ALPHA
    assert check_uniform(floor[~clamped], 10.0, 100.0) < 1.0  # continuous part exists
    assert np.all(raw.field("*", "batteryY") == 0) and np.all(raw.field("*", "gpsY") == 0)


def test_booleans_and_choices(raw, catalog):
    taper = np.array(raw.values[("Wing", "taperOffset")])
    assert p_binom(taper.sum(), len(taper), 0.5) > ALPHA
    for key, names in [
        (("Battery", "batteryType"), tuple(catalog.batteries)),
        (("Servo", "servoType"), tuple(catalog.servos)),
        (("Wing", "wingType"), tuple(catalog.wing_types)),
        (("Wing", "nacaProfile"), tuple(catalog.airfoils)),
    ]:
        got = Counter(raw.values[key])
        assert set(got) <= set(names), f"{key}: unknown values {set(got) - set(names)}"
        p = p_chi2([got[x] for x in names], [1.0] * len(names))
        assert p > ALPHA, f"{key}: not uniform over {len(names)} choices (p={p:.2e})"
    assert len(catalog.batteries) == 56 and len(catalog.servos) == 27 and len(catalog.airfoils) == 68


def test_prop_motor_pairs_uniform_over_table(raw, catalog):
    table = [(r.propeller, r.motor) for r in catalog.prop_motor_pairs]
    assert len(table) == 906
    assert set(raw.pairs) <= set(table), "a (propeller, motor) pair outside the pairing table"
    p = p_chi2([raw.pairs[x] for x in table], [1.0] * len(table))
    assert p > ALPHA, f"(prop, motor) pairs not uniform over the 906 rows (p={p:.2e})"


# ------------------------------------------------------------------ accepted designs (rejection + sizing)


def test_accepted_designs_valid_within_limits(accepted, catalog):
    bad = []
    props, wings = Counter(), Counter()
    for d in accepted:
        problems = validate(d.tree, catalog)  # default limits: 1–16 props, 0–12 wings
        if problems:
            bad.append((d.tree.name, [str(p) for p in problems]))
        c = count_parts(d.tree)
        props[c.propellers] += 1
        wings[c.wings] += 1
    assert not bad, f"{len(bad)} invalid designs, e.g. {bad[:3]}"
    assert min(props) >= 1 and max(props) <= 16, props
    assert max(wings) <= 12, wings
    assert all(w % 2 == 0 for w in wings), f"odd wing counts {sorted(w for w in wings if w % 2)}"
    assert set(props) == set(range(1, 17)), f"some propeller counts never occur: {sorted(props)}"


def test_accepted_designs_sized_and_named(accepted, catalog):
    import re

    pattern = re.compile(r"design_(\d+)_[0-9a-f]{32}")
    names = set()
    for d in accepted[:5000]:
        m = pattern.fullmatch(d.tree.name)
        assert m and int(m.group(1)) == d.k, d.tree.name
        names.add(d.tree.name)
        assert size_tree(d.tree, catalog) == d.tree, f"{d.tree.name}: fuselage is not the battery-sized one"
    assert len(names) == 5000


def test_accepted_designs_compile(accepted):
    from aircraftverse.design.compile import compile_netlist

    for d in accepted[:1500]:
        net = compile_netlist(d.tree)  # raises NetlistError for an illegal design
        c = count_parts(d.tree)
        assert net.count("Propeller") == c.propellers and net.count("Wing") == c.wings, d.tree.name


def test_rejection_rate(accepted):
    attempts = np.array([d.attempts for d in accepted])
    # measured: 1.17 draws per design on average (about 14 % of raw draws are rejected)
    assert 1.05 < attempts.mean() < 1.35, attempts.mean()


# ------------------------------------------------------------------ power: wrong generators are detected


def test_detects_wrong_terminal_probability(catalog):
    s = _raw_summary(DEFAULT_CONFIG.with_segment("general", p_terminal=0.66), catalog)
    assert check_terminal_fraction(s, "G") < ALPHA


def test_detects_normalised_centre_weights(catalog):
    wrong = DEFAULT_CONFIG.with_segment("center", terminals=((0.2 / 0.7, "PropArm"), (0.5 / 0.7, "AngledPropArm")))
    s = _raw_summary(wrong, catalog)
    assert check_terminal_types(s, "C") < ALPHA


def test_detects_wrong_general_terminal_weights(catalog):
    wrong = DEFAULT_CONFIG.with_segment(
        "general", terminals=((0.45, "PropArm"), (0.25, "AngledPropArm"), (0.2, "AngledWingArm"), (0.1, "WingArm")))
    s = _raw_summary(wrong, catalog)
    assert check_terminal_types(s, "G") < ALPHA


def test_detects_missing_cross_side_quirk(catalog):
    g = DEFAULT_CONFIG.segment_generators["general"]
    assert isinstance(g, GrammarSegmentGenerator)
    wrong = DEFAULT_CONFIG.with_segment("general", child_overrides=())  # side child from G, not C
    s = _raw_summary(wrong, catalog)
    assert min(check_terminal_types(s, "C"), check_terminal_fraction(s, "C")) < ALPHA


def test_detects_non_uniform_hubs(catalog):
    wrong = dataclasses.replace(DEFAULT_CONFIG, hub_types=HUBS_10 + ("ConnectedHub4_Sym",))  # 4_Sym twice
    s = _raw_summary(wrong, catalog, n_trees=N_POWER)
    assert check_hubs(s) < ALPHA


def test_detects_wrong_bend_atom(catalog):
    from aircraftverse.design.generator import Categorical, Uniform

    wrong = DEFAULT_CONFIG.with_parameters(angle=Categorical(((0.65, -90.0), (0.35, Uniform(-135.0, 135.0)))))
    s = _raw_summary(wrong, catalog, n_trees=N_POWER)
    assert check_atoms(s.fields(BEND_TYPES, "angle"), {-90.0: 0.7}, (-135.0, 135.0)) < ALPHA


def test_detects_wrong_range(catalog):
    from aircraftverse.design.generator import Uniform

    wrong = DEFAULT_CONFIG.with_parameters({"Wing.span": Uniform(200.0, 1900.0)})
    s = _raw_summary(wrong, catalog, n_trees=N_POWER)
    assert check_uniform(s.field("Wing", "span"), 200.0, 2000.0) < ALPHA
