"""A generative design model: a learned policy over the generator's decisions, conditioned on target metrics.

The generator (:mod:`aircraftverse.design.generator`) makes every decision of a design — hub type, segment
kinds, each parameter, catalog choices, (propeller, motor) pairs — from one stream of U[0, 1) doubles, and any
such stream gives a design of the grammar: the generator enforces the node kinds, hub fields, ranges and catalog
pairings itself. The model replaces the stream (:class:`PolicyStream`): before each draw the generator names
what is decided (``RandomStream.site``, e.g. ``"Wing.span"``), and the model returns a double from its learned
distribution for that decision given the decisions so far and the conditions (:data:`CONDITIONS`) — a
distribution over :data:`BINS` equal bins of [0, 1), uniform inside the chosen bin. So decoding is
grammar-constrained by construction: every sample is a design the generator could have drawn, and it parses,
validates and compiles (a draw the generator rejects — limits, illegal netlist — is redrawn, as for random
designs).

Training data: the decision record of each design of a dataset, replayed from the generator with its seed and
index (:func:`decision_record`), and the design's labels as conditions. Conditions are dropped at random while
training (each with probability :data:`CONDITION_DROPOUT`), so one model samples unconditioned, conditioned on any
subset, and with classifier-free guidance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import _libm as libm
from .. import _linalg as la
from ..design.gen_random import RandomStream
from ..errors import AircraftVerseError
from ..physics.outputs import HOVER_TIME, MASS, MAX_DISTANCE

#: bins of a decision's double; the model's output per draw
BINS = 128
#: the loss of the generator's own (uniform) draws [nats per decision]
UNIFORM_LOSS = math.log(BINS)
#: a training run's state, epoch by epoch, in the checkpoint folder (removed when training ends)
PROGRESS_FILE = "progress.pt"
#: the model shipped with the package (``sample`` without ``--model``)
DEFAULT_MODEL = Path(__file__).resolve().parent / "generative_model"
#: the metrics a sample can be conditioned on: name → (output.json key, unit)
CONDITIONS = {"hover_time": (HOVER_TIME, "s"), "max_distance": (MAX_DISTANCE, "m"), "mass": (MASS, "kg")}
#: conditions only the screen checks (the policy does not read them): ``interferences=0``, no part overlapping
#: another by the interference classifier (read as ``interferences<=0.5`` on its probability)
SCREEN_ONLY = ("interferences",)
#: probability of hiding each condition from a training sequence (and of hiding all of them)
CONDITION_DROPOUT = 0.5
ALL_DROPOUT = 0.2


def encode_condition(name: str, value: float) -> float:
    """A condition's value as the network reads it: log1p of the metric, scaled to about [0, 1]."""
    scale = {"hover_time": 8.0, "max_distance": 11.0, "mass": 4.0}[name]
    return math.log1p(max(float(value), 0.0)) / scale


@dataclass
class DecisionRecord:
    """The draws of one accepted design: ``sites`` (what each draw decided) and ``values`` (the doubles)."""

    sites: list[str] = field(default_factory=list)
    values: list[float] = field(default_factory=list)


class RecordingStream(RandomStream):
    """A :class:`RandomStream` that keeps the site and value of every draw of the current attempt."""

    __slots__ = ("record",)

    def __init__(self, rng, block: int = 64):
        super().__init__(rng, block)
        self.record = DecisionRecord()

    def attempt(self) -> None:
        self.record = DecisionRecord()

    def random(self) -> float:
        u = RandomStream.random(self)
        self.record.sites.append(self.site)
        self.record.values.append(u)
        return u


def decision_record(generator, seed: int, k: int) -> tuple[object, DecisionRecord]:
    """(tree, record) of design ``k`` of ``seed``: the generator's own draw, replayed with a recording stream."""
    from ..design.generator import design_streams

    hex_digits, rng = design_streams(seed, k)
    stream = RecordingStream(rng)
    draw = generator.draw_from(stream, f"design_{k}_{hex_digits}", k, where=f"seed {seed}, k {k}")
    return draw.tree, stream.record


@dataclass
class Vocabulary:
    """Site names → ids (0: a site the model never saw, sampled uniformly)."""

    sites: list[str]

    def __post_init__(self):
        self.index = {s: i + 1 for i, s in enumerate(self.sites)}

    def __len__(self) -> int:
        return len(self.sites) + 1

    def id(self, site: str) -> int:
        """The id of a site (0 if unknown)."""
        return self.index.get(site, 0)


def _net(n_sites: int, hidden: int, embed: int):
    """The policy network: a GRU over (site, previous bin, conditions) → logits over the next draw's bins."""
    import torch
    from torch import nn

    class PolicyNet(nn.Module):
        def __init__(self):
            super().__init__()
            self.site = nn.Embedding(n_sites, embed)
            self.prev = nn.Embedding(BINS + 1, embed)  # BINS: the start of a sequence
            self.cond = nn.Linear(2 * len(CONDITIONS), embed)
            self.cell = nn.GRU(embed, hidden, batch_first=True)
            self.head = nn.Sequential(nn.Linear(hidden + embed, hidden), nn.GELU(), nn.Linear(hidden, BINS))
            # start from the generator's own uniform draws: the network learns a tilt of them, so it is never
            # worse than the generator before it has learnt something (the decisions are uniform in the data;
            # only what the conditions say about them is there to learn)
            nn.init.zeros_(self.head[2].weight)
            nn.init.zeros_(self.head[2].bias)

        def forward(self, sites, prev, cond, state=None):
            c = self.cond(cond)[:, None, :]
            x = self.site(sites) + self.prev(prev) + c
            out, state = self.cell(x, state)
            return self.head(torch.cat([out, self.site(sites)], dim=-1)), state

    return PolicyNet()


# ----------------------------------------------------------------------------------------------- training data
@dataclass
class TrainingSet:
    """Decision records of a dataset's designs with their labels: ``labels[name]`` (n,) per condition."""

    names: list[str]
    records: list[DecisionRecord]
    labels: dict[str, np.ndarray]
    split: np.ndarray


def training_set(root, limit: int | None = None) -> TrainingSet:
    """The decision records of a built dataset's evaluated designs (replayed from the generator with the dataset's
    seed) and their labels; a dataset the generator does not reproduce is a user error."""
    from pathlib import Path

    from ..design.generator import Generator
    from ..design.load import read_tree
    from ..design.tree_io import dumps_tree
    from ..pipeline.dataset import Dataset
    from ..pipeline.record import failed_mask

    root = Path(root)
    if not (root / "build.json").is_file():
        raise AircraftVerseError("not a dataset folder built by `aircraftverse build` (no build.json)", file=str(root))
    seed = dataset_seed(root)
    index = Dataset(root).index
    if "status" in index:
        index = index[~failed_mask(index["status"])]
    keys = [key for key, _unit in CONDITIONS.values()]
    if any(key not in index for key in keys) or not len(index):
        raise AircraftVerseError("the dataset has no evaluated designs (no output.json labels)", file=str(root))
    index = index[index[keys].notna().all(axis=1)].sort_values("k")
    if limit is not None:
        index = index.head(limit)
    gen = Generator()
    records = []
    for i, (folder, k) in enumerate(zip(index["folder"], index["k"])):
        tree, rec = decision_record(gen, seed, int(k))
        if i < 20 and dumps_tree(tree) != dumps_tree(read_tree(root / str(folder) / "design_tree.json")):
            raise AircraftVerseError(f"{folder} is not design {k} of seed {seed} of this generator (built with "
                                     "another generator configuration or version?)", file=str(root / str(folder)))
        records.append(rec)
    labels = {c: index[key].to_numpy(dtype=float) for c, (key, _u) in CONDITIONS.items()}
    split = index["split"].astype(str).to_numpy() if "split" in index else np.array(["train"] * len(index))
    return TrainingSet([str(f) for f in index["folder"]], records, labels, split)


#: designs per file of a surrogate-labelled corpus (the unit of resumption)
CORPUS_CHUNK = 2000
#: the generator seed of surrogate-labelled designs is the dataset's plus this (never a dataset's own designs)
CORPUS_SEED_OFFSET = 7919


def dataset_seed(root) -> int:
    """The generator seed a dataset was built with (its ``build.json``; 0 without one)."""
    import json

    build = Path(root) / "build.json"
    return int(json.loads(build.read_text(encoding="utf-8")).get("spec", {}).get("seed", 0)) if build.is_file() else 0


def corpus_seed(root) -> int:
    """The generator seed of a dataset's surrogate-labelled corpus: its own seed + :data:`CORPUS_SEED_OFFSET`."""
    return dataset_seed(root) + CORPUS_SEED_OFFSET


def surrogate_corpus(folder, n: int, seed: int, models=None, progress=None) -> TrainingSet:
    """``n`` generator designs of seed ``seed`` labelled by the surrogates' predictions (default: the shipped
    predictors) as training designs, kept in ``folder`` in chunks of :data:`CORPUS_CHUNK` (a rerun reads the
    chunks it finds and makes the rest)."""
    from ..design.generator import Generator
    from .data import inputs_of_trees
    from .predict import load_predictors, predict_inputs

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    gen, names, records, labels = Generator(), [], [], {c: [] for c in CONDITIONS}
    for start in range(0, n, CORPUS_CHUNK):
        size = min(CORPUS_CHUNK, n - start)
        path = folder / f"corpus_s{seed}_{start + 1}-{start + size}.npz"
        if not path.is_file():
            models = models if models is not None else load_predictors()
            trees, chunk = [], []
            for k in range(start + 1, start + size + 1):
                tree, rec = decision_record(gen, seed, k)
                trees.append(tree)
                chunk.append(rec)
            cols = {}
            for b in range(0, size, 256):
                part = predict_inputs(inputs_of_trees(trees[b:b + 256]), models)
                for c in CONDITIONS:
                    cols.setdefault(c, []).append(part[SCREEN_COLUMNS[c]])
            _save_chunk(path, chunk, {c: np.concatenate(v) for c, v in cols.items()})
        chunk, chunk_labels = _load_chunk(path)
        records += chunk
        names += [f"s{seed}_design_{k}" for k in range(start + 1, start + size + 1)]
        for c in CONDITIONS:
            labels[c].append(chunk_labels[c])
        if progress is not None:
            progress(start + size)
    return TrainingSet(names, records, {c: np.concatenate(v) if v else np.zeros(0) for c, v in labels.items()},
                       np.array(["train"] * len(records)))


def _save_chunk(path: Path, records: list[DecisionRecord], labels: dict) -> None:
    import io

    from .._io import write_atomic

    sites = sorted({s for r in records for s in r.sites})
    index = {s: i for i, s in enumerate(sites)}
    buf = io.BytesIO()
    np.savez_compressed(buf, sites=np.array(sites), lengths=np.array([len(r.values) for r in records]),
                        site=np.array([index[s] for r in records for s in r.sites], dtype=np.int32),
                        value=np.array([v for r in records for v in r.values], dtype=np.float64),
                        **{f"label/{c}": v for c, v in labels.items()})
    write_atomic(path, buf.getvalue())


def _load_chunk(path: Path) -> tuple[list[DecisionRecord], dict]:
    with np.load(path) as z:
        sites, lengths, site, value = list(z["sites"]), z["lengths"], z["site"], z["value"]
        labels = {c: z[f"label/{c}"] for c in CONDITIONS}
    records, at = [], 0
    for n in lengths.tolist():
        records.append(DecisionRecord([str(sites[i]) for i in site[at:at + n]], value[at:at + n].tolist()))
        at += n
    return records, labels


def joined(*sets: TrainingSet) -> TrainingSet:
    """One training set of several (e.g. a dataset's designs and a surrogate-labelled corpus)."""
    return TrainingSet([n for t in sets for n in t.names], [r for t in sets for r in t.records],
                       {c: np.concatenate([t.labels[c] for t in sets]) for c in CONDITIONS},
                       np.concatenate([t.split for t in sets]))


# ----------------------------------------------------------------------------------------------- training
@dataclass(frozen=True)
class GenerativeConfig:
    """Network size and training settings (early stopping on the validation designs' loss)."""

    hidden: int = 128
    embed: int = 32
    epochs: int = 60
    batch_size: int = 128
    lr: float = 2e-3
    patience: int = 6
    seed: int = 0
    threads: int = 1


@dataclass
class GenerativeModel:
    """A trained policy: the vocabulary of sites, the weights (numpy), the conditions' quantiles, the curves."""

    vocab: Vocabulary
    config: GenerativeConfig
    weights: dict[str, np.ndarray]
    quantiles: dict[str, np.ndarray]
    train_loss: list[float] = field(default_factory=list)
    val_loss: list[float] = field(default_factory=list)
    best_epoch: int = -1
    seconds: float = 0.0
    n_train: int = 0


def _bins(values) -> np.ndarray:
    return np.minimum((np.asarray(values, dtype=float) * BINS).astype(np.int64), BINS - 1)


def _condition_matrix(ts: TrainingSet, idx: np.ndarray) -> np.ndarray:
    """(n, 2C) conditions of designs ``idx``: encoded values then ones (all present)."""
    vals = np.stack([[encode_condition(c, v) for v in ts.labels[c][idx]] for c in CONDITIONS], axis=1)
    return np.hstack([vals, np.ones_like(vals)])


def _batch(ts: TrainingSet, vocab: Vocabulary, idx, cond: np.ndarray):
    import torch

    recs = [ts.records[i] for i in idx]
    length = max(len(r.values) for r in recs)
    sites = np.zeros((len(recs), length), dtype=np.int64)
    target = np.full((len(recs), length), -100, dtype=np.int64)  # -100: padding, ignored by the loss
    prev = np.full((len(recs), length), BINS, dtype=np.int64)
    for row, r in enumerate(recs):
        n = len(r.values)
        sites[row, :n] = [vocab.id(s) for s in r.sites]
        b = _bins(r.values)
        target[row, :n] = b
        prev[row, 1:n] = b[:-1]
    return (torch.from_numpy(sites), torch.from_numpy(prev), torch.from_numpy(cond.astype(np.float32)),
            torch.from_numpy(target))


def _drop_conditions(cond: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Hide each condition with CONDITION_DROPOUT, all of them with ALL_DROPOUT (value and mask zeroed)."""
    c = len(CONDITIONS)
    keep = rng.random((len(cond), c)) >= CONDITION_DROPOUT
    keep &= (rng.random(len(cond)) >= ALL_DROPOUT)[:, None]
    out = cond.copy()
    out[:, :c] *= keep
    out[:, c:] = keep
    return out


def fit(ts: TrainingSet, config: GenerativeConfig = GenerativeConfig(), progress_file=None,
        on_epoch=None) -> GenerativeModel:
    """Train the policy on the training designs, stopping on the validation designs' loss; with
    ``progress_file`` the state after every epoch is saved there and a rerun resumes from it."""
    import time
    from pathlib import Path

    import torch

    torch.set_num_threads(config.threads)
    train = np.flatnonzero(ts.split == "train")
    val = np.flatnonzero(ts.split == "val")
    if len(train) < 50 or len(val) < 10:
        raise AircraftVerseError(f"too few designs to train the generative model ({len(train)} training, "
                                 f"{len(val)} validation; at least 50 and 10)")
    vocab = Vocabulary(sorted({s for i in train for s in ts.records[i].sites}))
    torch.manual_seed(config.seed)
    net = _net(len(vocab), config.hidden, config.embed)
    opt = torch.optim.Adam(net.parameters(), lr=config.lr)
    loss_fn = torch.nn.CrossEntropyLoss(ignore_index=-100)
    rng = np.random.default_rng(config.seed)
    cond_train, cond_val = _condition_matrix(ts, train), _condition_matrix(ts, val)
    state = {"epoch": 0, "train_loss": [], "val_loss": [], "best": math.inf, "best_epoch": -1, "best_state": None,
             "seconds": 0.0}
    progress_file = Path(progress_file) if progress_file else None
    fingerprint = (str(config), len(train), len(val), tuple(vocab.sites))
    if progress_file is not None and progress_file.is_file():
        saved = torch.load(progress_file, weights_only=False)
        if saved.get("fingerprint") == fingerprint:
            net.load_state_dict(saved["net"])
            opt.load_state_dict(saved["opt"])
            rng.bit_generator.state = saved["rng"]
            state = saved["state"]
    val_drop = _drop_conditions(cond_val, np.random.default_rng(config.seed + 1))
    lengths = np.array([len(ts.records[i].values) for i in train])
    if state["best_state"] is None:  # the start (the generator's own uniform draws) is the first candidate: a
        # tilt is kept only where it beats the generator on the validation designs
        state["best"] = _loss(net, ts, vocab, val, val_drop, loss_fn)
        state["best_state"] = {k: v.detach().clone() for k, v in net.state_dict().items()}
    while state["epoch"] < config.epochs and state["epoch"] - state["best_epoch"] <= config.patience:
        t0 = time.perf_counter()
        net.train()
        cond = _drop_conditions(cond_train, rng)
        total, count = 0.0, 0
        for pos in _length_batches(lengths, config.batch_size, rng):
            sites, prev, c, target = _batch(ts, vocab, train[pos], cond[pos])
            logits, _ = net(sites, prev, c)
            loss = loss_fn(logits.reshape(-1, BINS), target.reshape(-1))
            opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
            opt.step()
            n = int((target >= 0).sum())
            total, count = total + float(loss.detach()) * n, count + n
        val_loss = _loss(net, ts, vocab, val, val_drop, loss_fn)
        state["train_loss"].append(total / count)
        state["val_loss"].append(val_loss)
        if val_loss < state["best"]:
            state["best"], state["best_epoch"] = val_loss, state["epoch"]
            state["best_state"] = {k: v.detach().clone() for k, v in net.state_dict().items()}
        state["epoch"] += 1
        state["seconds"] += time.perf_counter() - t0
        if progress_file is not None:
            progress_file.parent.mkdir(parents=True, exist_ok=True)
            tmp = progress_file.with_name(progress_file.name + ".tmp")
            torch.save({"fingerprint": fingerprint, "net": net.state_dict(), "opt": opt.state_dict(),
                        "rng": rng.bit_generator.state, "state": state}, tmp)
            tmp.replace(progress_file)
        if on_epoch is not None:
            on_epoch(state["epoch"], state["train_loss"][-1], val_loss, state["seconds"])
    net.load_state_dict(state["best_state"])
    weights = {k: v.detach().numpy().astype(np.float64) for k, v in net.state_dict().items()}
    qs = np.linspace(0.0, 1.0, 1001)
    quantiles = {c: np.quantile(ts.labels[c][train], qs) for c in CONDITIONS}
    return GenerativeModel(vocab, config, weights, quantiles, state["train_loss"], state["val_loss"],
                           state["best_epoch"], state["seconds"], len(train))


def _length_batches(lengths: np.ndarray, batch_size: int, rng: np.random.Generator) -> list[np.ndarray]:
    """Batches of positions of similar length (less padding for the GRU), in random order: a random order is
    cut into runs of 32 batches, each run sorted by length."""
    order = rng.permutation(len(lengths))
    run = 32 * batch_size
    batches = []
    for start in range(0, len(order), run):
        chunk = order[start:start + run]
        chunk = chunk[np.argsort(lengths[chunk], kind="stable")]
        batches += [chunk[i:i + batch_size] for i in range(0, len(chunk), batch_size)]
    return [batches[i] for i in rng.permutation(len(batches))]


def _loss(net, ts, vocab, idx, cond, loss_fn) -> float:
    import torch

    net.eval()
    total, count = 0.0, 0
    with torch.no_grad():
        for start in range(0, len(idx), 512):
            sites, prev, c, target = _batch(ts, vocab, idx[start:start + 512], cond[start:start + 512])
            logits, _ = net(sites, prev, c)
            n = int((target >= 0).sum())
            total += float(loss_fn(logits.reshape(-1, BINS), target.reshape(-1))) * n
            count += n
    return total / count


# ----------------------------------------------------------------------------------------------- sampling
def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + libm.exp(-x))


class _Policy:
    """The network's step in numpy with sums in a fixed order and the C library's exp/tanh: the same doubles,
    so the same samples, on every CPU whatever BLAS kernel it picks."""

    def __init__(self, model: GenerativeModel):
        w = model.weights
        t = {k: np.ascontiguousarray(w[k].T) for k in ("cond.weight", "cell.weight_ih_l0", "cell.weight_hh_l0",
                                                          "head.0.weight", "head.2.weight")}
        self.site, self.prev = w["site.weight"], w["prev.weight"]
        self.cond_w, self.cond_b = t["cond.weight"], w["cond.bias"]  # *_w: transposed, for x @ W.T
        self.w_ih, self.w_hh = t["cell.weight_ih_l0"], t["cell.weight_hh_l0"]
        self.b_ih, self.b_hh = w["cell.bias_ih_l0"], w["cell.bias_hh_l0"]
        self.h1_w, self.h1_b = t["head.0.weight"], w["head.0.bias"]
        self.h2_w, self.h2_b = t["head.2.weight"], w["head.2.bias"]
        self.hidden = self.w_hh.shape[0]
        #: the last layer is zero (training kept the start): every draw is the generator's uniform one, and the
        #: network need not run (the same doubles: the bins' running sum is 1, 2, …, BINS either way)
        self.uniform = not np.any(self.h2_w) and not np.any(self.h2_b)

    def condition(self, cond: np.ndarray) -> np.ndarray:
        """The conditions' embedding (added to every step's input)."""
        return la.vecmat(cond, self.cond_w) + self.cond_b

    def step(self, site: int, prev: int, c: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(logits over the bins, next state) of one draw."""
        s = self.site[site]
        x = s + self.prev[prev] + c
        gi = la.vecmat(x, self.w_ih) + self.b_ih
        gh = la.vecmat(h, self.w_hh) + self.b_hh
        n = self.hidden
        r = _sigmoid(gi[:n] + gh[:n])
        z = _sigmoid(gi[n:2 * n] + gh[n:2 * n])
        cand = libm.tanh(gi[2 * n:] + r * gh[2 * n:])
        h = (1.0 - z) * cand + z * h
        a = la.vecmat(np.concatenate([h, s]), self.h1_w) + self.h1_b
        a = 0.5 * a * (1.0 + _erf(a / math.sqrt(2.0)))  # GELU (torch's exact form)
        return la.vecmat(a, self.h2_w) + self.h2_b, h


#: the bins' running sum of a zero-logit (uniform) draw
_UNIFORM_CDF = np.arange(1.0, BINS + 1.0)


def _erf(x: np.ndarray) -> np.ndarray:
    return np.array([math.erf(v) for v in x.tolist()])


class PolicyStream(RandomStream):
    """A stream whose doubles the model draws, decision by decision, for the generator to turn into a design.

    ``cond`` is the (2C,) condition vector (values then presence); ``guidance`` > 1 is classifier-free guidance
    (logits pushed away from the unconditioned ones by that factor); ``rng`` draws the bins and the doubles
    inside them, so a sample depends on the model, the conditions and the seed only.
    """

    __slots__ = ("policy", "vocab", "cond", "free", "guidance", "temperature", "_h", "_hf", "_prev", "record")

    def __init__(self, model: GenerativeModel, cond: np.ndarray, rng: np.random.Generator, *,
                 guidance: float = 1.0, temperature: float = 1.0, policy: _Policy | None = None):
        super().__init__(rng)
        self.policy = policy or _Policy(model)
        self.vocab = model.vocab
        self.cond = self.policy.condition(np.asarray(cond, dtype=float))
        self.free = self.policy.condition(np.zeros(2 * len(CONDITIONS)))
        self.guidance, self.temperature = float(guidance), float(temperature)
        self.attempt()

    def attempt(self) -> None:
        self._h = np.zeros(self.policy.hidden)
        self._hf = np.zeros(self.policy.hidden)
        self._prev = BINS
        self.record = DecisionRecord()

    def random(self) -> float:
        site = self.vocab.id(self.site)
        rng = self.rng
        if site == 0:  # a decision the model never saw: the generator's own uniform draw
            u = float(rng.random())
        else:
            if self.policy.uniform:
                cdf = _UNIFORM_CDF
            else:
                logits, self._h = self.policy.step(site, self._prev, self.cond, self._h)
                if self.guidance != 1.0:
                    free, self._hf = self.policy.step(site, self._prev, self.free, self._hf)
                    logits = free + self.guidance * (logits - free)
                z = logits / self.temperature
                cdf = np.cumsum(libm.exp(z - z.max()))  # a running sum: the same order everywhere
            b = min(int(np.searchsorted(cdf, float(rng.random()) * cdf[-1], side="right")), BINS - 1)
            u = (b + float(rng.random())) / BINS
        self._prev = min(int(u * BINS), BINS - 1)
        self.record.sites.append(self.site)
        self.record.values.append(u)
        return u


# ----------------------------------------------------------------------------------------------- conditions
@dataclass(frozen=True)
class Condition:
    """One condition of a sample: ``name`` (a key of :data:`CONDITIONS`), ``op`` (``=``, ``<=``, ``>=``), value."""

    name: str
    op: str
    value: float


def parse_condition(text: str) -> Condition:
    """``hover_time=300``, ``mass<=8``, ``max_distance>=5000`` → a :class:`Condition`; anything else is a user
    error that names what is expected."""
    import re

    m = re.fullmatch(r"\s*([a-z_]+)\s*(<=|>=|=)\s*([-+0-9.eE]+)\s*", text)
    if not m:
        raise AircraftVerseError(f"condition {text!r}: expected NAME=VALUE, NAME<=VALUE or NAME>=VALUE "
                                 f"(NAME one of: {', '.join(CONDITIONS)})")
    name, op, raw = m.groups()
    if name in SCREEN_ONLY:
        if op != "=" or raw.strip() not in ("0", "0.0"):
            raise AircraftVerseError(f"condition {text!r}: expected interferences=0 (designs whose parts do not "
                                     "overlap)")
        from .metrics import THRESHOLD

        return Condition(name, "<=", THRESHOLD)  # screened on the interference classifier's probability
    if name not in CONDITIONS:
        raise AircraftVerseError(f"condition {text!r}: unknown metric {name!r}; expected one of: "
                                 f"{', '.join((*CONDITIONS, *SCREEN_ONLY))}")
    try:
        value = float(raw)
    except ValueError:
        raise AircraftVerseError(f"condition {text!r}: {raw!r} is not a number") from None
    if not math.isfinite(value) or value < 0 or (op in ("=", "<=") and name == "mass" and value <= 0):
        raise AircraftVerseError(f"condition {text!r}: impossible ({name} in {CONDITIONS[name][1]} is "
                                 f"{'positive' if name == 'mass' else 'at least 0'})")
    return Condition(name, op, value)


def _targets(model: GenerativeModel, conditions: list[Condition], rng: np.random.Generator) -> np.ndarray:
    """The condition vector of one sample: ``=`` values as given; a ``<=`` / ``>=`` bound becomes a value drawn
    from the training designs' distribution of that metric on the allowed side (their quantiles)."""
    cond = np.zeros(2 * len(CONDITIONS))
    names = list(CONDITIONS)
    for c in conditions:
        if c.name in SCREEN_ONLY:
            continue
        i = names.index(c.name)
        if c.op == "=":
            value = c.value
        else:
            q = model.quantiles[c.name]
            allowed = q[q <= c.value] if c.op == "<=" else q[q >= c.value]
            if not len(allowed):
                raise AircraftVerseError(f"condition {c.name}{c.op}{c.value:g}: no training design is there "
                                         f"(range {q[0]:g} to {q[-1]:g} {CONDITIONS[c.name][1]})")
            value = float(allowed[int(rng.integers(len(allowed)))])
        cond[i] = encode_condition(c.name, value)
        cond[len(names) + i] = 1.0
    return cond


#: the prediction column (:data:`aircraftverse.learn.predict.PREDICTIONS`) the screen reads for each condition
SCREEN_COLUMNS = {"hover_time": "hover_time_s", "max_distance": "max_distance_m", "mass": "mass_kg",
                  "interferences": "interference_probability"}


@dataclass(frozen=True)
class Screen:
    """The surrogates as a critic of the policy's proposals: a sample is the first of its candidates whose
    predictions meet every condition (an ``=`` within ``tolerance`` of its value), at most ``tries`` candidates
    (then the one that misses least), predicted ``batch`` at a time at first, twice as many each time after (at
    most 64).

    ``models`` are predictors as :func:`aircraftverse.learn.predict.load_predictors` gives them (default: the
    shipped ones).
    """

    models: dict | None = None
    tolerance: float = 0.1
    tries: int = 500
    batch: int = 4

    def __post_init__(self):
        if not 0 < self.tolerance < 1:
            raise AircraftVerseError(f"screen tolerance {self.tolerance!r}: expected a fraction in (0, 1)")
        if self.tries < 1 or self.batch < 1:
            raise AircraftVerseError(f"screen tries {self.tries!r} and batch {self.batch!r}: expected >= 1")


@dataclass
class Sample:
    """One sampled design: the generator's draw, and with a screen the candidates it took (``tries``), whether its
    predictions met the conditions (``met``) and those predictions (``predicted``: condition name → value)."""

    draw: object
    tries: int = 1
    met: bool | None = None
    predicted: dict = field(default_factory=dict)


def miss(conditions, predicted: dict) -> float:
    """How far predictions are from meeting the conditions: 0 when they all hold, else the largest miss relative
    to the condition's value (an ``=`` condition holds within its tolerance, already taken off by the caller)."""
    worst = 0.0
    for c, tol in conditions:
        p, v = predicted[c.name], c.value
        if c.op == "=":
            gap = max(abs(p - v) - tol * v, 0.0)
        elif c.op == "<=":
            gap = max(p - v, 0.0)
        else:
            gap = max(v - p, 0.0)
        worst = max(worst, gap / max(v, 1.0))
    return worst


def _candidate(model, policy, generator, conditions, seed: int, k: int, j: int, guidance, temperature, compile):
    """Candidate ``j`` of sample ``k`` (candidate 0 is the unscreened sample ``k``)."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), k, 0x6E4] + ([j] if j else [])))
    cond = _targets(model, conditions, rng)
    stream = PolicyStream(model, cond, rng, guidance=guidance, temperature=temperature, policy=policy)
    return generator.draw_from(stream, f"design_{k}", k, compile=compile, where=f"sample {k}")


def sample(model: GenerativeModel, n: int, *, conditions=(), seed: int = 0, guidance: float = 1.0,
           temperature: float = 1.0, compile: bool = True, generator=None, screen: Screen | None = None
           ) -> list[Sample]:
    """``n`` designs drawn by the model (named ``design_<k>``), each the first candidate the ``screen`` keeps when
    one is given and there are conditions: sample ``k`` depends on the model, the conditions, ``seed``, ``k`` and
    the screen only (not on ``n`` or the screen's batch)."""
    from ..design.generator import Generator

    conditions = [parse_condition(c) if isinstance(c, str) else c for c in conditions]
    generator = generator or Generator()
    policy = _Policy(model)
    models = None
    if screen is not None and conditions:
        from .predict import load_predictors

        models = screen.models if screen.models is not None else load_predictors()
    out = []
    for k in range(1, n + 1):
        if models is None:
            draw = _candidate(model, policy, generator, conditions, seed, k, 0, guidance, temperature, compile)
            out.append(Sample(draw))
        else:
            out.append(_screened(model, policy, generator, conditions, seed, k, guidance, temperature, compile,
                                 screen, models))
    return out


def _screened(model, policy, generator, conditions, seed, k, guidance, temperature, compile, screen, models):
    """Sample ``k``: candidates in batches until the surrogates say one meets the conditions."""
    from .data import inputs_of_trees
    from .predict import predict_inputs

    with_tol = [(c, screen.tolerance if c.op == "=" else 0.0) for c in conditions]
    best, start, size = None, 0, screen.batch
    while start < screen.tries:
        draws = [_candidate(model, policy, generator, conditions, seed, k, j, guidance, temperature, compile)
                 for j in range(start, min(start + size, screen.tries))]
        cols = predict_inputs(inputs_of_trees([d.tree for d in draws]), models)
        for i, d in enumerate(draws):
            predicted = {c: float(cols[SCREEN_COLUMNS[c]][i]) for c in (*CONDITIONS, *SCREEN_ONLY)}
            gap = miss(with_tol, predicted)
            if best is None or gap < best[0]:
                best = (gap, Sample(d, start + i + 1, gap == 0.0, predicted))
            if gap == 0.0:
                return best[1]
        start, size = start + len(draws), min(2 * size, 64)  # an easy condition wastes few predictions, a hard
        # one pays few calls
    best[1].tries = screen.tries
    return best[1]


# ----------------------------------------------------------------------------------------------- checkpoints
#: the ``format`` of a generative checkpoint's ``model.json``
GENERATIVE_FORMAT = "aircraftverse-generative-1"


def save(model: GenerativeModel, folder) -> None:
    """Write ``model.json`` (vocabulary, settings, curves) and ``weights.npz`` (float32 weights, quantiles)."""
    import dataclasses
    import io
    import json
    from pathlib import Path

    from .._io import write_atomic

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    np.savez_compressed(buf, **{f"w/{k}": v.astype(np.float32) for k, v in model.weights.items()},
                        **{f"q/{k}": v for k, v in model.quantiles.items()})
    write_atomic(folder / "weights.npz", buf.getvalue())
    meta = {"format": GENERATIVE_FORMAT, "model": "generative", "bins": BINS, "conditions": list(CONDITIONS),
            "sites": model.vocab.sites, "config": dataclasses.asdict(model.config), "n_train": model.n_train,
            "best_epoch": model.best_epoch, "seconds": round(model.seconds, 1),
            "train_loss": [round(v, 6) for v in model.train_loss], "val_loss": [round(v, 6) for v in model.val_loss]}
    write_atomic(folder / "model.json", json.dumps(meta, indent=1) + "\n")


def load_default() -> GenerativeModel:
    """The generative model shipped with the package (``tools/train_generative.py`` trains it); missing (a
    damaged install) is a user error that says how to get one."""
    if not (DEFAULT_MODEL / "model.json").is_file():
        raise AircraftVerseError("the generative model shipped with the package is missing (damaged install?): "
                                 "train one with `aircraftverse train --model generative --data DIR --out CKPT` and "
                                 "pass --model CKPT", file=str(DEFAULT_MODEL))
    return load(DEFAULT_MODEL)


def load(folder) -> GenerativeModel:
    """The generative model saved in ``folder``; a missing, damaged or other-kind checkpoint is a user error."""
    import json
    from pathlib import Path

    folder = Path(folder)
    meta_path = folder / "model.json"
    if not meta_path.is_file():
        raise AircraftVerseError("not a model checkpoint folder (no model.json)", file=str(folder))
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise AircraftVerseError(f"unreadable model.json ({err})", file=str(meta_path)) from None
    if not isinstance(meta, dict) or meta.get("format") != GENERATIVE_FORMAT:
        kind = meta.get("model") if isinstance(meta, dict) else None
        raise AircraftVerseError(f"not a generative model checkpoint ({f'a {kind} model' if kind else 'other format'}"
                                 f"); train one with `aircraftverse train --model generative`", file=str(meta_path))
    try:
        with np.load(folder / "weights.npz") as z:
            weights = {k[2:]: z[k].astype(np.float64) for k in z.files if k.startswith("w/")}
            quantiles = {k[2:]: z[k] for k in z.files if k.startswith("q/")}
        if meta["bins"] != BINS or meta["conditions"] != list(CONDITIONS):
            raise ValueError("bins or conditions of another version")
        return GenerativeModel(Vocabulary(list(meta["sites"])), GenerativeConfig(**meta["config"]), weights,
                               quantiles, meta["train_loss"], meta["val_loss"], int(meta["best_epoch"]),
                               float(meta["seconds"]), int(meta["n_train"]))
    except (OSError, KeyError, TypeError, ValueError) as err:
        raise AircraftVerseError(f"damaged generative checkpoint ({type(err).__name__}: {err})",
                                 file=str(folder)) from None
