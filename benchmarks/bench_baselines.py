"""Benchmark: one training epoch of the paper-size sequence baselines, random batches against length-bucketed
ones (issue #32: make the paper's baselines affordable on 2 cores), and the share of a step spent in the
749-wide input layer (what an exact sparse product of that layer could save at most).

Both orders see the same designs, model, optimiser and batch size (512, the paper's) in the same run::

    python benchmarks/bench_baselines.py --data /work/data/av2k --designs 2000
"""

from __future__ import annotations

import argparse
import time


def _epoch_seconds(net, data, order, batch_size: int, loss_fn, threads: int) -> tuple[float, float, int]:
    """(seconds of one SGD epoch over ``order``, seconds of the input layer's forward + backward, real tokens /
    computed positions)."""
    import torch

    from aircraftverse.learn.trainer import _index_batches

    torch.set_num_threads(threads)
    opt = torch.optim.SGD(net.parameters(), lr=0.1)
    net.train()
    t0 = time.perf_counter()
    computed = real = 0
    for index in _index_batches(len(data), batch_size, order):
        (tokens, lengths), target = data.batch(index)
        computed += tokens.shape[0] * tokens.shape[1]
        real += int(lengths.sum())
        opt.zero_grad(set_to_none=True)
        loss = loss_fn(net(tokens, lengths), target)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 0.5)
        opt.step()
    seconds = time.perf_counter() - t0
    layer = net.encoder if hasattr(net, "encoder") else net.embedding
    t1 = time.perf_counter()
    for index in _index_batches(len(data), batch_size, order):
        (tokens, lengths), _ = data.batch(index)
        out = layer(tokens)
        out.sum().backward()
    return seconds, time.perf_counter() - t1, real / computed


def main() -> None:
    """Print the epoch seconds of both batch orders and their ratio, per model."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="/work/data/av2k", help="a built dataset folder")
    ap.add_argument("--designs", type=int, default=2000, help="training designs per epoch")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    import torch

    from aircraftverse.learn.data import load_learning_set
    from aircraftverse.learn.models import PROFILES, make_model
    from aircraftverse.learn.tasks import TASKS
    from aircraftverse.learn.trainer import bce_with_logits_loss, bucketed_order, build_model

    data = load_learning_set(args.data)
    idx = data.indices("train")[: args.designs]
    inputs = data.inputs.subset(idx)
    y = (data.outputs["Hover_Time"][idx] > 0).astype("float32")
    profile = PROFILES["paper"]
    for name in ("transformer", "lstm"):
        model = make_model(name, TASKS["hover"], profile)
        model._prepare(inputs)
        seqs = model.data(inputs, y)
        gen = torch.Generator().manual_seed(0)
        order = torch.randperm(len(seqs), generator=gen)
        rows = {}
        for label, o in (("random", order), ("bucketed", bucketed_order(order, seqs.lengths(), 512, gen))):
            net = build_model(model.net_class(), model.net_config(), seed=0)
            rows[label] = _epoch_seconds(net, seqs, o, 512, bce_with_logits_loss, args.threads)
        (r, r_in, r_real), (b, b_in, b_real) = rows["random"], rows["bucketed"]
        print(f"{name}: {len(seqs)} designs, epoch random {r:.1f} s ({r_real:.0%} real positions), bucketed "
              f"{b:.1f} s ({b_real:.0%}) -> {r / b:.2f}x; input layer fwd+bwd {r_in / r:.1%} of a random epoch, "
              f"{b_in / b:.1%} of a bucketed one")


if __name__ == "__main__":
    main()
