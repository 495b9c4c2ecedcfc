"""Propeller and wing counts of the generator beside the paper's Figure 4 (spec §8.2).

Draws N designs (default 27,714, the size of the released dataset) with the default generator
(rejection to 1–16 propellers / 0–12 wings, as in the original CLI), counts propellers and wings
after symmetry expansion, and writes

* ``docs/figures/generator_props_wings.png``: two bar charts (fraction of designs per count),
  ours beside the paper's;
* ``docs/figures/generator_props_wings.md``: the same numbers as a Markdown table.

Usage::

    .venv/bin/python tools/plot_generator_distribution.py [-n 27714] [--seed 0] [--out docs/figures]

About 10 s for the default N on one core.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np

from aircraftverse.design.generator import Generator, raw_trees
from aircraftverse.design.validate import count_parts

#: paper Figure 4 (spec §8.2): counts over the 27,714 released designs
PAPER_PROPS = dict(zip(range(1, 17), (322, 2365, 1040, 7574, 465, 9803, 424, 2036,
                                       246, 986, 127, 1401, 81, 385, 78, 381)))
PAPER_WINGS = dict(zip(range(0, 13, 2), (21371, 4253, 1271, 439, 238, 54, 88)))


def count(n_designs: int, seed: int) -> tuple[Counter, Counter, Counter, float]:
    """Propeller and wing counts of ``n_designs`` accepted designs, hub counts, mean draws."""
    gen = Generator()
    props, wings, hubs = Counter(), Counter(), Counter()
    attempts = 0
    for k in range(1, n_designs + 1):
        d = gen.draw(seed, k)
        c = count_parts(d.tree)
        props[c.propellers] += 1
        wings[c.wings] += 1
        hubs[d.tree.hub.node_type] += 1
        attempts += d.attempts
    return props, wings, hubs, attempts / n_designs


def raw_fraction_within_limits(n_trees: int, seed: int) -> float:
    """Fraction of raw draws with 1–16 propellers and ≤ 12 wings (the acceptance rate)."""
    gen = Generator()
    ok = sum(gen.is_within_limits(t) for t in raw_trees(gen, seed, n_trees))
    return ok / n_trees


def table(ours: Counter, paper: dict, label: str) -> list[str]:
    n_ours, n_paper = sum(ours.values()), sum(paper.values())
    rows = [f"| {label} | paper count | paper % | ours count | ours % | ours − paper (points) |",
            "|---:|---:|---:|---:|---:|---:|"]
    for key in sorted(set(paper) | set(ours)):
        p, o = paper.get(key, 0), ours.get(key, 0)
        rows.append(f"| {key} | {p} | {100 * p / n_paper:.1f} | {o} | {100 * o / n_ours:.1f} | "
                    f"{100 * (o / n_ours - p / n_paper):+.1f} |")
    tv = 0.5 * sum(abs(ours.get(k, 0) / n_ours - paper.get(k, 0) / n_paper) for k in set(paper) | set(ours))
    rows.append(f"| Σ | {n_paper} | 100 | {n_ours} | 100 | total variation distance {100 * tv:.1f} % |")
    return rows


def plot(props: Counter, wings: Counter, path: Path, n_designs: int, seed: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6), constrained_layout=True)
    for ax, ours, paper, label in ((axes[0], props, PAPER_PROPS, "propellers"), (axes[1], wings, PAPER_WINGS, "wings")):
        keys = sorted(set(paper) | set(ours))
        x = np.arange(len(keys))
        po = np.array([paper.get(k, 0) for k in keys]) / sum(paper.values())
        oo = np.array([ours.get(k, 0) for k in keys]) / sum(ours.values())
        ax.bar(x - 0.2, 100 * po, 0.4, label="paper Fig. 4 (released dataset, filtered)", color="#888888")
        ax.bar(x + 0.2, 100 * oo, 0.4, label="this generator (raw + rejection)", color="#1f77b4")
        ax.set_xticks(x, [str(k) for k in keys])
        ax.set_xlabel(f"number of {label} per design")
        ax.set_ylabel("share of designs [%]")
        ax.legend(frameon=False, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(f"Propeller and wing counts: {n_designs:,} generated designs (seed {seed}) "
                 f"vs the paper's 27,714", fontsize=11)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=27_714, help="number of designs (default 27714)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "docs" / "figures")
    args = ap.parse_args(argv)
    props, wings, hubs, mean_attempts = count(args.n, args.seed)
    acceptance = raw_fraction_within_limits(20_000, args.seed)
    png = args.out / "generator_props_wings.png"
    plot(props, wings, png, args.n, args.seed)
    lines = [
        f"Generated with `tools/plot_generator_distribution.py -n {args.n} --seed {args.seed}` "
        f"(default generator, limits 1–16 propellers / 0–12 wings; {mean_attempts:.3f} draws per accepted "
        f"design, {100 * acceptance:.1f} % of raw draws accepted).",
        "",
        *table(props, PAPER_PROPS, "propellers"),
        "",
        *table(wings, PAPER_WINGS, "wings"),
        "",
        "Hub types of the accepted designs (uniform before rejection):",
        "",
        "| hub | count | % |",
        "|---|---:|---:|",
        *(f"| {h.removeprefix('ConnectedHub')} | {c} | {100 * c / args.n:.1f} |" for h, c in sorted(hubs.items())),
        "",
    ]
    md = args.out / "generator_props_wings.md"
    md.write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    print(f"wrote {png} and {md}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
