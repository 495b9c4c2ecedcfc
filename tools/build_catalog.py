#!/usr/bin/env python3
"""Build the committed component catalog (``src/aircraftverse/catalog/data/``) from ``../shared/data``.

Reads the AircraftVerse corpus (``corpus/corpus_dic.json``), the SwRI corpora
(``corpus/corpus_data.json``, ``corpus/corpus_static_dump.json``), ``Aero_Corpus.csv``,
``components_v2.json``, ``prop_motor_pairing.csv`` and the 348 APC ``PER3_*.dat`` tables, and
writes two files in the project's own format:

* ``catalog.json``: every component record (SI fields + the raw source values), structural parts,
  the CAD component library, the (propeller, motor) pairs; one record per line.
* ``propeller_tables.npz``: the valid RPM blocks of every PER3 table as exact int16 values
  (J·100, Ct·10⁴, Cp·10⁴; the files print 2 and 4 decimals), re-gridded at load time.

The output is byte-identical on every rebuild from the same inputs. Usage::

    python tools/build_catalog.py [--shared ../shared/data] [--out DIR] [--check]
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import math
import sys
import zipfile
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO_ROOT / "src"))

from aircraftverse.catalog.propeller_table import read_per3_blocks  # noqa: E402

SCHEMA_VERSION = 1
DEFAULT_SHARED = REPO_ROOT.parent / "shared" / "data"
DEFAULT_OUT = REPO_ROOT / "src" / "aircraftverse" / "catalog" / "data"
JSON_NAME = "catalog.json"
NPZ_NAME = "propeller_tables.npz"
#: Integer scale of the PER3 columns J, Ct, Cp (printed with 2, 4, 4 decimals).
TABLE_SCALE = (100, 10_000, 10_000)
WING_TYPES = ("Wing_vert_hole", "Wing_horiz_hole")
EXPECTED = {"Motor": 146, "Battery": 56, "Propeller": 348, "airfoils": 68, "Servo": 27, "Sensor": 6}
#: SwRI classes kept as structural/auxiliary parts, with the catalog section they go to.
PART_SECTIONS = {
    "Tube": "tubes",
    "Flange": "flanges",
    "Para_Hub_2": "hubs",
    "Para_Hub_3": "hubs",
    "Para_Hub_4": "hubs",
    "Para_Hub_5": "hubs",
    "Para_Hub_6": "hubs",
    "UAV_Fuselage": "fuselages",
    "Sensor": "sensors",
    "Servo": "servos",
    "CargoCase": "cargo_cases",
    "Cargo": "cargos",
    "BatteryController": "battery_controllers",
    "Orient": "orients",
    "Wing": "wings",
}


class BuildError(Exception):
    """The source data does not look as expected."""


def mm(text) -> float:
    """Convert a corpus length in mm (number or string) to m."""
    return float(text) / 1000.0


def mohm(value: float) -> float:
    """Convert a corpus resistance in mΩ to Ω, dividing only when > 1 (as the SwRI FDM does)."""
    value = float(value)
    return value / 1000.0 if value > 1.0 else value


def load_sources(shared: Path) -> dict:
    """Read every source file; return them in a dict with their SHA-256 digests."""
    corpus = shared / "corpus"
    files = {
        "corpus_dic": corpus / "corpus_dic.json",
        "corpus_data": corpus / "corpus_data.json",
        "static_dump": corpus / "corpus_static_dump.json",
        "components": corpus / "components_v2.json",
        "aero": corpus / "Aero_Corpus.csv",
        "pairing": corpus / "prop_motor_pairing.csv",
    }
    for path in files.values():
        if not path.is_file():
            raise BuildError(f"missing source file {path}")
    raw = {k: p.read_bytes() for k, p in files.items()}
    src = {
        "corpus_dic": json.loads(raw["corpus_dic"]),
        "corpus_data": json.loads(raw["corpus_data"]),
        "static_dump": json.loads(raw["static_dump"]),
        "components": json.loads(raw["components"]),
        "aero": list(csv.reader(io.StringIO(raw["aero"].decode("utf-8-sig")))),
        "pairing": list(csv.reader(io.StringIO(raw["pairing"].decode("utf-8")))),
        "per3_dir": shared / "apc_per3",
    }
    src["digests"] = {
        f"corpus/{files[k].name}": hashlib.sha256(raw[k]).hexdigest() for k in sorted(files)
    }
    return src


def swri_index(corpus_data: list) -> dict:
    """Index the SwRI corpus by (class, model); refuse duplicates."""
    out = {}
    for item in corpus_data:
        key = (item["class"], item["model"])
        if key in out:
            raise BuildError(f"duplicate SwRI corpus entry {key}")
        out[key] = item
    return out


def check_agreement(kind: str, name: str, raw: dict, props: dict, notes: list) -> None:
    """Record every corpus_dic attribute whose SwRI value differs (or is missing)."""
    for key, value in raw.items():
        if key not in props:
            notes.append(f"{kind} {name}: {key} missing in corpus_data.json")
        elif float(props[key]) != value:
            notes.append(f"{kind} {name}: {key} = {value!r} in corpus_dic, {props[key]!r} in corpus_data.json")


def build_motor(name: str, raw: dict, props: dict) -> dict:
    """Motor record: SI fields from corpus_dic (MAX_POWER from the SwRI corpus), raw values kept."""
    return {
        "name": name,
        "mass_kg": raw["WEIGHT"],
        "kv_rpm_per_V": raw["KV"],
        "kv_rad_s_per_V": raw["KV"] * 2.0 * math.pi / 60.0,
        "kt_Nm_per_A": raw["KT"],
        "km_Nm_per_sqrtW": raw["KM"],
        "resistance_ohm": mohm(raw["INTERNAL_RESISTANCE"]),
        "idle_current_A": raw["IO_IDLE_CURRENT_10V"],
        "max_current_A": raw["MAX_CURRENT"],
        "max_power_W": float(props["MAX_POWER"]),
        "can_diameter_m": mm(raw["CAN_DIAMETER"]),
        "can_length_m": mm(raw["CAN_LENGTH"]),
        "length_m": mm(raw["LENGTH"]),
        "total_length_m": mm(raw["TOTAL_LENGTH"]),
        "shaft_diameter_m": mm(raw["SHAFT_DIAMETER"]),
        "min_cells": int(raw["Min_Cells"]),
        "max_cells": int(raw["Max_Cells"]),
        "esc_bec_class": int(raw["ESC_BEC_Class"]),
        "cost_usd": raw["COST"],
        "raw": raw,
        "properties": props,
    }


def build_battery(name: str, raw: dict, props: dict) -> dict:
    """Battery record: SI fields from corpus_dic, cell arrangement and chemistry from SwRI."""
    cells = props["NUMBER_OF_CELLS"].upper()
    series, _, parallel = cells.partition("S")
    return {
        "name": name,
        "mass_kg": raw["WEIGHT"],
        "capacity_mAh": raw["CAPACITY"],
        "voltage_V": raw["VOLTAGE"],
        "cells_series": int(series),
        "cells_parallel": int(parallel.rstrip("P") or 1),
        "cont_discharge_rate_C": raw["CONT_DISCHARGE_RATE"],
        "peak_discharge_rate_C": raw["PEAK_DISCHARGE_RATE"],
        "pack_resistance_ohm": mohm(raw["PACK_RESISTANCE"]),
        "length_m": mm(raw["LENGTH"]),
        "width_m": mm(raw["WIDTH"]),
        "thickness_m": mm(raw["THICKNESS"]),
        "chemistry": props.get("CHEMISTRY_TYPE", ""),
        "cost_usd": raw["COST"],
        "raw": raw,
        "properties": props,
    }


def build_propeller(name: str, raw: dict, props: dict, index: int) -> dict:
    """Propeller record; ``table_index`` points into the NPZ file."""
    return {
        "name": name,
        "diameter_m": mm(raw["DIAMETER"]),
        "pitch_m": mm(raw["PITCH"]),
        "hub_thickness_m": mm(raw["HUB_THICKNESS"]),
        "shaft_diameter_m": mm(raw["SHAFT_DIAMETER"]),
        "mass_kg": raw["WEIGHT"],
        "performance_file": props["Performance_File"],
        "raw": raw,
        "properties": props,
        "table_index": index,
    }


AIRFOIL_FIELDS = (
    ("CL Max", "cl_max"),
    ("AoA @ CL Max [deg.]", "alpha_cl_max_deg"),
    ("AoA @ L0 [deg.]", "alpha_zero_lift_deg"),
    ("dCl/dAoA Slope [1/deg.]", "cl_alpha_per_deg"),
    ("CD0 Min", "cd0_min"),
    ("CL Max / CD0 Min", "cl_max_over_cd0_min"),
    ("CM0", "cm0"),
    ("CD Min", "cd_min"),
    ("(L/D) Max", "ld_max"),
    ("CL @ (L/D) Max", "cl_at_ld_max"),
)


def build_airfoils(rows: list) -> list:
    """Airfoil records keyed by the 4-digit profile; raw keeps every column."""
    header, body = rows[0], [r for r in rows[1:] if r]
    expected = ["Name"] + [c for c, _ in AIRFOIL_FIELDS]
    if header != expected:
        raise BuildError(f"Aero_Corpus.csv header {header!r}, expected {expected!r}")
    out = []
    for r in body:
        raw = {"Name": r[0]}
        raw.update((h, float(v)) for h, v in zip(header[1:], r[1:]))
        profile = r[0].replace("NACA", "").strip()
        if len(profile) != 4 or not profile.isdigit():
            raise BuildError(f"airfoil name {r[0]!r} is not 'NACA dddd'")
        rec = {"profile": profile, "name": r[0]}
        rec.update((f, raw[c]) for c, f in AIRFOIL_FIELDS)
        rec["raw"] = raw
        out.append(rec)
    return out


def part_base(item: dict, static: dict) -> dict:
    """The common :class:`~aircraftverse.catalog.records.Part` fields of a SwRI corpus entry."""
    st = static.get(item["model"], {})
    return {
        "name": item["model"],
        "component_type": item["class"],
        "connectors": list(item.get("connectors", [])),
        "parameters": {
            k: [v.get("assigned"), v.get("minimum"), v.get("maximum")]
            for k, v in item.get("parameters", {}).items()
        },
        "properties": dict(item.get("properties", {})),
        "cad_part": st.get("cad_part"),
        "cad_connectors": {k: v["cad"] for k, v in st.get("conns", {}).items() if "cad" in v},
    }


def build_part(item: dict, static: dict) -> dict:
    """A structural/auxiliary part record with the typed SI fields of its class."""
    rec = part_base(item, static)
    p = rec["properties"]
    cls = item["class"]
    if cls == "Tube":
        rec.update(od_m=mm(p["OD"]), id_m=mm(p["ID"]))
    elif cls == "Flange":
        rec.update(box_m=mm(p["BOX"]), od_m=mm(p["OD"]))
    elif cls.startswith("Para_Hub_"):
        rec.update(
            n_side_connectors=int(p["NUMHORZCONN"]),
            diameter_m=mm(item["parameters"]["DIAMETER"]["assigned"]),
        )
    elif cls == "UAV_Fuselage":
        rec.update(wall_thickness_m=mm(p["WALL_THICKNESS"]))
    elif cls == "Sensor":
        rec.update(
            manufacturer=p.get("Manufacturer", ""),
            model=p.get("Model", ""),
            mass_kg=float(p["WEIGHT"]),
            length_m=mm(p["LENGTH"]),
            width_m=mm(p["WIDTH"]),
            height_m=mm(p["HEIGHT"]),
        )
    elif cls == "Servo":
        rec.update(
            mass_kg=float(p["WEIGHT"]),
            servo_class=p.get("Servo_Class", ""),
            len_a_m=mm(p["LENA"]),
            len_b_m=mm(p["LENB"]),
            len_c_m=mm(p["LENC"]),
            len_d_m=mm(p["Servo_Thickness"]),
            len_e_m=mm(p["LENE"]),
            len_f_m=mm(p["LENF"]),
        )
    elif cls == "CargoCase":
        rec.update(
            mass_kg=float(p["WEIGHT"]),
            length_m=mm(p["LENGTH"]),
            width_m=mm(p["WIDTH"]),
            height_m=mm(p["HEIGHT"]),
            od_m=mm(p["OD"]),
        )
    elif cls == "Cargo":
        rec.update(
            mass_kg=float(item["parameters"]["WEIGHT"]["assigned"]),
            length_m=mm(p["LENGTH"]),
            width_m=mm(p["WIDTH"]),
            height_m=mm(p["HEIGHT"]),
        )
    return rec


def build_cad_components(components: list) -> list:
    """The CAD library by component type (first occurrence; duplicates must be identical)."""
    seen: dict = {}
    for rec in components:
        t = rec["component_type"]
        if t in seen:
            if seen[t] != rec:
                raise BuildError(f"components_v2.json: duplicate type {t!r} differs")
            continue
        seen[t] = rec
    out = []
    for t, rec in seen.items():
        choices = list(rec["component_choices"])
        if t == "Wing":
            choices += [w for w in WING_TYPES if w not in choices]  # aircraftverse-spec §3.6
        out.append(
            {
                "component_type": t,
                "choices": choices,
                "connectors": list(rec["connectors"]),
                "params": list(rec["params"]),
            }
        )
    return out


def encode_blocks(blocks, name: str):
    """Return (rpm list, row counts, int16 rows) of PER3 blocks, checking they are exact."""
    scale = np.array(TABLE_SCALE, dtype=np.float64)
    rpms, counts, parts = [], [], []
    for rpm, rows in blocks:
        if rpm != int(rpm):
            raise BuildError(f"{name}: non-integer RPM {rpm!r}")
        ints = np.rint(rows * scale)
        if np.abs(ints).max() > np.iinfo(np.int16).max or not np.array_equal(ints / scale, rows):
            raise BuildError(f"{name}: PER3 values not representable as int16 with scale {TABLE_SCALE}")
        rpms.append(int(rpm))
        counts.append(rows.shape[0])
        parts.append(ints.astype(np.int16))
    return rpms, counts, parts


def write_npz(path: Path, arrays: dict) -> bytes:
    """Write a deflated NPZ with fixed zip metadata (byte-identical rebuilds); return its bytes."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for key in sorted(arrays):
            member = io.BytesIO()
            np.lib.format.write_array(member, np.ascontiguousarray(arrays[key]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, member.getvalue(), compresslevel=9)
    data = buf.getvalue()
    path.write_bytes(data)
    return data


def dump_json(doc: dict) -> str:
    """Serialise the catalog with one record per line (stable, diff-friendly)."""
    def one(x):
        return json.dumps(x, ensure_ascii=False, separators=(",", ":"), allow_nan=False)

    lines = ["{"]
    keys = list(doc)
    for i, key in enumerate(keys):
        value = doc[key]
        end = "," if i < len(keys) - 1 else ""
        if isinstance(value, list) and value and isinstance(value[0], (dict, list)):
            lines.append(f"{one(key)}:[")
            for j, item in enumerate(value):
                lines.append(one(item) + ("," if j < len(value) - 1 else ""))
            lines.append("]" + end)
        else:
            lines.append(f"{one(key)}:{one(value)}{end}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def build(shared: Path, out: Path) -> list:
    """Build both catalog files into ``out``; return the notes (source discrepancies)."""
    src = load_sources(shared)
    dic = src["corpus_dic"]
    swri = swri_index(src["corpus_data"])
    static = src["static_dump"]
    notes: list = []

    for cat in ("Motor", "Battery", "Propeller"):
        if len(dic[cat]) != EXPECTED[cat]:
            raise BuildError(f"corpus_dic has {len(dic[cat])} {cat} entries, expected {EXPECTED[cat]}")
        missing = [n for n in dic[cat] if (cat, n) not in swri]
        if missing:
            raise BuildError(f"{cat} names missing in corpus_data.json: {missing}")
        for name, raw in dic[cat].items():
            check_agreement(cat, name, raw, swri[(cat, name)]["properties"], notes)

    motors = [build_motor(n, r, swri[("Motor", n)]["properties"]) for n, r in dic["Motor"].items()]
    batteries = [build_battery(n, r, swri[("Battery", n)]["properties"]) for n, r in dic["Battery"].items()]

    # propellers and their PER3 tables
    propellers, all_rpm, all_counts, all_rows, prop_nblocks = [], [], [], [], []
    per3 = src["per3_dir"]
    for i, (name, raw) in enumerate(dic["Propeller"].items()):
        props = swri[("Propeller", name)]["properties"]
        pf = props.get("Performance_File")
        if not pf:
            raise BuildError(f"propeller {name} has no Performance_File")
        st = static.get(name, {}).get("props", {}).get("Performance_File")
        if st is not None and st != pf:
            notes.append(f"Propeller {name}: Performance_File {pf!r} vs {st!r} in corpus_static_dump.json")
        if not (per3 / pf).is_file():
            raise BuildError(f"propeller {name}: PER3 file {pf} not found in {per3}")
        rpms, counts, rows = encode_blocks(read_per3_blocks(per3 / pf), pf)
        all_rpm += rpms
        all_counts += counts
        all_rows += rows
        prop_nblocks.append(len(rpms))
        propellers.append(build_propeller(name, raw, props, i))
    pf_names = [p["performance_file"] for p in propellers]
    if len(set(pf_names)) != len(pf_names):
        notes.append("several propellers share a PER3 file")

    airfoils = build_airfoils(src["aero"])
    if len(airfoils) != EXPECTED["airfoils"]:
        raise BuildError(f"{len(airfoils)} airfoils, expected {EXPECTED['airfoils']}")

    sections: dict = {s: [] for s in dict.fromkeys(PART_SECTIONS.values())}
    for item in src["corpus_data"]:
        section = PART_SECTIONS.get(item["class"])
        if section is None:
            continue
        if item.get("properties", {}).get("CORPUS", "UAV").upper() not in ("UAV", "BOTH"):
            continue
        sections[section].append(build_part(item, static))
    for cls in ("Servo", "Sensor"):
        n = len(sections[PART_SECTIONS[cls]])
        if n != EXPECTED[cls]:
            raise BuildError(f"{n} {cls} parts, expected {EXPECTED[cls]}")
    wing_names = [w["name"] for w in sections["wings"]]
    if sorted(wing_names) != sorted(WING_TYPES):
        raise BuildError(f"wing parts {wing_names}, expected {WING_TYPES}")
    sections["wings"].sort(key=lambda w: WING_TYPES.index(w["name"]))

    cad = build_cad_components(src["components"])
    cad_by_type = {c["component_type"]: c for c in cad}
    for cat in ("Motor", "Battery", "Propeller"):
        if set(cad_by_type[cat]["choices"]) != set(dic[cat]):
            notes.append(f"components_v2.json {cat} choices differ from corpus_dic names")
    servo_names = [s["name"] for s in sections["servos"]]
    if cad_by_type["Servo"]["choices"] != servo_names:
        notes.append("servo order of corpus_data.json differs from components_v2.json")

    header, *rows = src["pairing"]
    if header[1:3] != ["Propeller", "Motor"]:
        raise BuildError(f"prop_motor_pairing.csv header {header[:3]!r}")
    pairs = [[r[1], r[2], int(r[0])] for r in rows if r]
    for prop, motor, _ in pairs:
        if prop not in dic["Propeller"] or motor not in dic["Motor"]:
            raise BuildError(f"pair ({prop}, {motor}) names an unknown component")

    wing_types = list(dic["Wing"])
    if wing_types != list(WING_TYPES):
        raise BuildError(f"corpus_dic Wing entries {wing_types}, expected {WING_TYPES}")

    doc = {
        "format": "aircraftverse-catalog",
        "schema_version": SCHEMA_VERSION,
        "sources": src["digests"],
        "table_file": NPZ_NAME,
        "wing_types": wing_types,
        "servo_names": servo_names,
        "motors": motors,
        "batteries": batteries,
        "propellers": propellers,
        "airfoils": airfoils,
        **sections,
        "cad_components": cad,
        "prop_motor_pairs": pairs,
        "notes": notes,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / JSON_NAME).write_text(dump_json(doc), encoding="utf-8")

    block_start = np.concatenate([[0], np.cumsum(all_counts)]).astype(np.int32)
    prop_block_start = np.concatenate([[0], np.cumsum(prop_nblocks)]).astype(np.int32)
    write_npz(
        out / NPZ_NAME,
        {
            "names": np.array([p["name"] for p in propellers]),
            "rpm": np.array(all_rpm, dtype=np.int32),
            "block_start": block_start,
            "prop_block_start": prop_block_start,
            "rows": np.concatenate(all_rows, axis=0).astype(np.int16),
            "scale": np.array(TABLE_SCALE, dtype=np.float64),
        },
    )
    return notes


def main(argv=None) -> int:
    """Command line entry point; returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shared", type=Path, default=DEFAULT_SHARED,
                    help="the shared data folder (default: ../shared/data next to the repo)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder")
    ap.add_argument("--check", action="store_true",
                    help="build into a temporary folder and fail if it differs from --out")
    args = ap.parse_args(argv)
    if not args.shared.is_dir():
        print(f"error: shared data folder {args.shared} not found (use --shared)", file=sys.stderr)
        return 2
    try:
        if args.check:
            import tempfile

            with tempfile.TemporaryDirectory() as tmp:
                build(args.shared, Path(tmp))
                stale = [n for n in (JSON_NAME, NPZ_NAME)
                         if (Path(tmp) / n).read_bytes() != (args.out / n).read_bytes()]
            if stale:
                print(f"catalog out of date: {', '.join(stale)} (run `make catalog`)", file=sys.stderr)
                return 1
            print("catalog up to date")
            return 0
        notes = build(args.shared, args.out)
    except BuildError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    for note in notes:
        print(f"note: {note}")
    sizes = ", ".join(f"{n} {(args.out / n).stat().st_size / 1024:.0f} KiB" for n in (JSON_NAME, NPZ_NAME))
    print(f"wrote {args.out} ({sizes})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
