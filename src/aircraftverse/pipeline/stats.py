"""Dataset summaries: a text table and the paper's Figure 4 analogue (counts and metric scatters)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from .._io import figure_bytes, write_atomic
from ..physics.outputs import HEADLINE_KEYS, HOVER_TIME, MASS, MAX_DISTANCE, MAX_SPEED, OUTPUT_UNITS
from .record import failed_mask, status_kinds

#: paper Figure 4 counts (27,714 designs): propellers 1…16 and wings 0, 2, …, 12
PAPER_PROPELLER_COUNTS = dict(zip(range(1, 17), (322, 2365, 1040, 7574, 465, 9803, 424, 2036, 246, 986, 127, 1401,
                                                 81, 385, 78, 381)))
PAPER_WING_COUNTS = dict(zip(range(0, 13, 2), (21371, 4253, 1271, 439, 238, 54, 88)))


def _ok(df):
    return df[~failed_mask(df["status"])] if "status" in df else df


def _count_label(value) -> str:
    return str(int(value)) if isinstance(value, float) and value.is_integer() else str(value)


def summary_table(df) -> str:
    """A readable summary of an index DataFrame: counts, statuses, distributions, metric ranges."""
    lines = [f"designs: {len(df)}"]
    if "status" in df:
        for status, count in Counter(status_kinds(df["status"])).most_common():
            lines.append(f"  {status:<10} {count:>7} ({count / max(1, len(df)):.1%})")
    ok = _ok(df)
    for col, title in (("hub_type", "hub types"), ("n_propellers", "propellers per design"),
                       ("n_wings", "wings per design")):
        if col in ok and ok[col].notna().any():
            counts = ok[col].value_counts().sort_index()
            missing = int(ok[col].isna().sum())
            # counts are whole numbers even where a missing value made the column float
            lines.append(f"{title}: " + ", ".join(f"{_count_label(k)}: {v}" for k, v in counts.items())
                         + (f", unknown: {missing}" if missing else ""))
    shown = HEADLINE_KEYS
    metrics = [(k, OUTPUT_UNITS[k].strip("-")) for k in shown]
    present = [(m, u) for m, u in metrics if m in ok and ok[m].notna().any()]
    if present:
        lines.append(f"{'metric':<14}{'unit':<6}{'min':>10}{'median':>10}{'max':>10}{'non-zero':>10}"
                     f"{'median>0':>10}")
        for m, u in present:
            s = ok[m].dropna()
            pos = s[s > 0]
            median_pos = f"{pos.median():>10.3g}" if len(pos) else f"{'-':>10}"
            lines.append(f"{m:<14}{u:<6}{s.min():>10.3g}{s.median():>10.3g}{s.max():>10.3g}{(s > 0).mean():>10.1%}"
                         f"{median_pos}")
    time_cols = [c for c in df.columns if c.startswith("time_") and c.endswith("_s")
                 and c not in ("time_total_s", "time_cpu_s")]  # the stages only, not their sum or the CPU time
    if time_cols:
        lines.append("median seconds per stage: " + ", ".join(
            f"{c[5:-2]} {df[c].median():.3f}" for c in time_cols if df[c].notna().any()))
    return "\n".join(lines)


def summary_figure(df, path, fmt: str = "png") -> Path:
    """Write the Figure 4 analogue (2 × 3 panels) as a picture (PNG by default) and return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = _ok(df)
    fig, axes = plt.subplots(2, 3, figsize=(18, 9))
    for ax, col, title in ((axes[0, 0], "n_propellers", "Number of propellers"),
                           (axes[0, 1], "n_wings", "Number of wings")):
        counts = ok[col].dropna().astype(int).value_counts().sort_index() if col in ok else []
        if len(counts):
            bars = ax.bar(counts.index.astype(str), counts.values, color="#4c72b0")
            ax.bar_label(bars, fontsize=8)
        ax.set_title(title)
        ax.set_ylabel("designs")
    scatters = ((axes[0, 2], MASS, HOVER_TIME, "Mass (kg)", "Hover Time (s)"),
                (axes[1, 0], MASS, MAX_SPEED, "Mass (kg)", "Max. Vel. (m/s)"),
                (axes[1, 1], MASS, MAX_DISTANCE, "Mass (kg)", "Max. Dist. (m)"),
                (axes[1, 2], HOVER_TIME, MAX_DISTANCE, "Hover Time (s)", "Max. Dist. (m)"))
    for ax, x, y, xl, yl in scatters:
        if x in ok and y in ok:
            ax.scatter(ok[x], ok[y], s=4 if len(ok) > 2000 else 30, alpha=0.4 if len(ok) > 2000 else 0.7,
                       marker=".", rasterized=True)
            if not (ok[y].fillna(0) > 0).any():
                ax.text(0.5, 0.5, f"no design with {yl} > 0", transform=ax.transAxes, ha="center", va="center",
                        color="#d62728")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
    fig.suptitle(f"{len(ok)} designs")
    fig.tight_layout()
    write_atomic(path, figure_bytes(fig, fmt, dpi=80))
    return Path(path)
