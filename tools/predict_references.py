"""Print a Markdown table of the shipped predictors on the seven AircraftVerse reference designs.

The reference designs (``../shared/reference/aircraftverse``) were evaluated by the original Creo +
SwRI pipeline and never trained on; the table goes to ``docs/learn.md``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

REFERENCE = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "aircraftverse"


def main() -> int:
    from aircraftverse.design.load import design_paths
    from aircraftverse.learn.predict import predict_designs

    folders = design_paths(REFERENCE)
    if not folders:
        print(f"no reference designs under {REFERENCE}", file=sys.stderr)
        return 2
    frame = predict_designs(folders)
    print("| design | hovers (reference) | P(hover) | hover right | Hover_Time ref / predicted [s] | "
          "Mass ref / predicted [kg] | mass error | Max_Distance ref / predicted [km] | "
          "Max_Speed ref / predicted [m/s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    right = within = 0
    for folder, row in zip(folders, frame.itertuples()):
        ref = json.loads((folder / "output.json").read_text())
        hovers = ref["Hover_Time"] > 0
        ok = bool(row.hover) == hovers
        err = row.mass_kg / ref["Mass"] - 1.0
        right += ok
        within += abs(err) <= 0.05
        print(f"| {folder.name} | {'yes' if hovers else 'no'} | {row.hover_probability:.3f} | {'yes' if ok else 'NO'} "
              f"| {ref['Hover_Time']:.1f} / {row.hover_time_s:.1f} | {ref['Mass']:.3f} / {row.mass_kg:.3f} "
              f"| {err:+.1%} | {ref['Max_Distance'] / 1000:.2f} / {row.max_distance_m / 1000:.2f} "
              f"| {ref['Max_Speed']:.1f} / {row.max_speed_mps:.1f} |")
    print(f"\nhover right on {right} of {len(folders)}; mass within 5 % on {within} of {len(folders)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
