"""Fit the surrogate features' drag-area model (geometry.drag.DRAG_AREA_COEF) on a dataset's training split.

The model: each wind case's body drag area = a least-squares combination of the free-stream (unshielded)
Cd·A of the tubes, motors, flanges and fuselage (geometry.drag.free_drag) plus a constant; the targets are
the geometry stage's shielded areas in ``index.parquet``. Prints the coefficient array and the fit's
errors on held-back training designs.

    python tools/fit_drag_areas.py --data /work/data/av20k --n 3000 --seed 0
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from aircraftverse.catalog import Catalog
from aircraftverse.design.load import read_netlist
from aircraftverse.geometry.drag import free_drag
from aircraftverse.geometry.placement import place
from aircraftverse.geometry.drag import DRAG_AREA_GROUPS, drag_area_terms

TARGETS = ["drag_X_fuseuu_m2", "drag_Y_fusevv_m2", "drag_Z_fuseww_m2"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, type=Path, help="dataset folder with index.parquet")
    ap.add_argument("--n", type=int, default=3000, help="training designs to use (default 3000)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    index = pd.read_parquet(args.data / "index.parquet")
    index = index[(index["split"] == "train") & index[TARGETS].notna().all(axis=1)]
    index = index.sample(min(args.n, len(index)), random_state=args.seed)
    catalog = Catalog.load()
    terms = np.array([drag_area_terms(free_drag(place(read_netlist(args.data / f), catalog)))
                      for f in index["folder"]])                                   # (n, 3, groups + 1)
    target = index[TARGETS].to_numpy()
    fit = np.arange(len(index)) < int(0.8 * len(index))
    coef = np.zeros((3, len(DRAG_AREA_GROUPS) + 1))
    for case in range(3):
        coef[case] = np.linalg.lstsq(terms[fit, case], target[fit, case], rcond=None)[0]
        rel = np.abs(terms[~fit, case] @ coef[case] / target[~fit, case] - 1.0)
        print(f"case {'xyz'[case]}: median relative error {np.median(rel):.3f}, p90 {np.percentile(rel, 90):.3f} "
              f"({int((~fit).sum())} held-back designs)")
    print("columns:", [*DRAG_AREA_GROUPS, "constant"])
    print("DRAG_AREA_COEF = np.array(" + np.array2string(coef.round(4), separator=", ") + ")")


if __name__ == "__main__":
    main()
