"""The dataset card (``README.md`` with the Hub's YAML header) and the Croissant metadata of an export."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..physics.outputs import OUTPUT_KEYS, OUTPUT_UNITS, TRIMS_COLUMNS
from .finalize import CROISSANT_CONTEXT, croissant_provenance
from .shards import (FILE_COLUMNS, HF, MANIFEST, RAW_NPY_COLUMNS, SOURCE_TAR, TAR_INDEX, TAR_INDEX_COLUMNS,
                     member_name, parquet_schema)
from .store import DATACARD

if TYPE_CHECKING:
    from .export import ExportManifest

LICENSE = "cc-by-4.0"


def _feature(arrow_type) -> dict:
    """The Hub's YAML description of an Arrow type (``datasets.Features`` in YAML form)."""
    import pyarrow as pa

    if pa.types.is_list(arrow_type) or pa.types.is_fixed_size_list(arrow_type):
        inner = _feature(arrow_type.value_type)
        out = {"list": inner["dtype"] if set(inner) == {"dtype"} else inner}
        if pa.types.is_fixed_size_list(arrow_type):
            out["length"] = arrow_type.list_size
        return out
    names = {pa.int64(): "int64", pa.string(): "string", pa.binary(): "binary", pa.float32(): "float32",
             pa.float64(): "float64"}
    return {"dtype": names[arrow_type]}


def card_header(manifest: "ExportManifest") -> dict:
    """The card's YAML header: licence, configs (the splits' files), and for Parquet the features and splits."""
    splits = [s for s, n in manifest.splits.items() if n]
    pattern = "data/{s}-*.parquet" if manifest.format == HF else "{s}-*.tar"
    header = {"license": LICENSE, "pretty_name": "aircraftverse designs",
              "tags": ["aircraft", "uav", "engineering-design", "3d", "point-cloud", "surrogate-modeling"],
              "size_categories": [_size_category(manifest.designs)],
              "configs": [{"config_name": "default", "default": True,
                           "data_files": [{"split": s, "path": pattern.format(s=s)} for s in splits]}]}
    if manifest.format == HF:
        schema = parquet_schema(manifest.files)
        header["dataset_info"] = {
            "features": [{"name": f.name, **_feature(f.type)} for f in schema],
            "splits": [{"name": s, "num_bytes": sum(sh.bytes for sh in manifest.shards if sh.split == s),
                        "num_examples": manifest.splits[s]} for s in splits],
        }
    return header


def _size_category(n: int) -> str:
    for limit, name in ((1_000, "n<1K"), (10_000, "1K<n<10K"), (100_000, "10K<n<100K"), (1_000_000, "100K<n<1M")):
        if n < limit:
            return name
    return "n>1M"


def card(manifest: "ExportManifest", root: Path) -> str:
    """The export's ``README.md``: the Hub's YAML header, how to load it, what each column or member holds,
    and the source dataset's own data card."""
    import yaml

    header = yaml.safe_dump(card_header(manifest), sort_keys=False, default_flow_style=False)
    counts = ", ".join(f"{s} {n:,}" for s, n in manifest.splits.items())
    source_card = root / DATACARD
    source = source_card.read_text(encoding="utf-8") if source_card.is_file() else "(the source has no data card)\n"
    source = source.replace("\n# ", "\n## ", 1) if source.startswith("# ") else source
    body = _parquet_text(manifest) if manifest.format == HF else _webdataset_text(manifest)
    return f"""---
{header}---

# aircraftverse designs ({manifest.format} export)

{manifest.designs:,} electric UAV designs in the AircraftVerse format ({counts}), exported by aircraftverse
{manifest.aircraftverse_version} in {len(manifest.shards)} shards. The design files are those of the dataset
folder, byte for byte: `aircraftverse import . --out DATASET` rebuilds the folder layout (`design_<k>/` with
the design files, `records/`, `index.parquet`, `splits.json`, the data card) from `{SOURCE_TAR}` and the shards,
checked against `{MANIFEST}` (each shard's size and sha256).

{body}
The PyTorch datasets of the project read this export directly:

```python
from torch.utils.data import DataLoader
from aircraftverse.learn.torchdata import ShardDesigns, collate_designs

loader = DataLoader(ShardDesigns(".", split="train", points=2048), batch_size=64, num_workers=2,
                    collate_fn=collate_designs)
```

## The source dataset's data card

{source}"""


def _parquet_text(manifest: "ExportManifest") -> str:
    rows = ["| column | type | holds |", "|---|---|---|",
            "| `k`, `id`, `folder`, `split`, `status` | int64, string | the design's number, name, folder, split and "
            "status (`ok`, `no_trim`) |"]
    holds = {"design_tree.json": "the symbolic design tree (JSON text)",
             "design_seq.json": "its pre-order sequence (JSON text)",
             "design_low_level.json": "the component netlist (JSON text)",
             "Geom.stp": "the STEP assembly (mm)", "cadfile.stl": "the binary STL (mm, z down)",
             "pointCloud.npy": "the point cloud: (x, y, z) float32 triples in mm",
             "output.json": "the 16 performance metrics (JSON text; each also a float64 column below)",
             "trims.npy": f"the 51 × 12 steady trims at 0–50 m/s; columns {', '.join(TRIMS_COLUMNS)}"}
    for name in manifest.files:
        rows.append(f"| `{FILE_COLUMNS[name]}` | {_type_text(name)} | `{name}`: {holds[name]} |")
    if "output.json" in manifest.files:
        rows.append("| " + ", ".join(f"`{k}`" for k in OUTPUT_KEYS) + " | float64 | the `output.json` values ("
                    + ", ".join(f"{k} [{u}]" for k, u in OUTPUT_UNITS.items() if u != "-") + ") |")
    raw = [RAW_NPY_COLUMNS[n] for n in manifest.files if n in RAW_NPY_COLUMNS]
    if raw:
        rows.append(f"| {', '.join(f'`{c}`' for c in raw)} | binary | null, unless the `.npy` file is not what "
                    "`numpy.save` writes of its array (then its bytes, and the typed column is null) |")
    table = "\n".join(rows)
    return f"""## Loading

```python
from datasets import load_dataset

ds = load_dataset("parquet", data_dir="data")                 # or load_dataset(".") / from the Hub
stream = load_dataset("parquet", data_dir="data", split="train", streaming=True)
```

One Parquet table per split (`data/<split>-NNNNN.parquet`, zstd, row groups of ≤ 128 MiB of design files).
The schema's metadata (`aircraftverse.export`) repeats the units and the trims' column names.

{table}
"""


def _type_text(name: str) -> str:
    return {"Geom.stp": "binary", "cadfile.stl": "binary", "pointCloud.npy": "list of float32[3]",
            "trims.npy": "float64[12][51]"}.get(name, "string")


def _webdataset_text(manifest: "ExportManifest") -> str:
    members = ", ".join(f"`{member_name('design_<k>', n)}`" for n in manifest.files)
    return f"""## Loading

```python
import webdataset as wds

ds = wds.WebDataset("train-{{000000..000009}}.tar").decode()   # the shard names are in {MANIFEST}
for sample in ds:
    sample["__key__"], sample["output.json"], sample["pointCloud.npy"]
```

Tar shards per split (`<split>-NNNNNN.tar`); each design's files are consecutive members named
{members} (the WebDataset key is `design_<k>`; WebDataset lower-cases the extensions it reports, so
`Geom.stp` and `pointCloud.npy` come as `geom.stp` and `pointcloud.npy`). `{TAR_INDEX}` has one row per
design: its shard, the byte offset and size of its members there (for random access), its split and status
and every `output.json` value.
"""


def croissant(manifest: "ExportManifest", root: Path) -> dict:
    """Croissant 1.0 metadata of the export: its shards as file sets and one record set of the designs."""
    if manifest.format == HF:
        schema = parquet_schema(manifest.files)
        distribution = [{"@type": "cr:FileSet", "@id": "parquet-shards", "name": "parquet-shards",
                         "encodingFormat": "application/x-parquet", "includes": "data/*.parquet"}]
        types = {"int64": "sc:Integer", "string": "sc:Text", "double": "sc:Float", "float": "sc:Float",
                 "binary": "sc:Text"}
        columns = [(f.name, types[str(f.type)]) for f in schema if str(f.type) in types
                   and str(f.type) != "binary"]
    else:
        distribution = [{"@type": "cr:FileObject", "@id": TAR_INDEX, "name": TAR_INDEX, "contentUrl": TAR_INDEX,
                         "encodingFormat": "application/x-parquet", "sha256": manifest.tar_index.sha256}] + [
            {"@type": "cr:FileObject", "@id": s.name, "name": s.name, "contentUrl": s.name,
             "encodingFormat": "application/x-tar", "sha256": s.sha256} for s in manifest.shards]
        columns = [(name, kind) for name, kind in TAR_INDEX_COLUMNS]
    where = {"fileSet": {"@id": "parquet-shards"}} if manifest.format == HF else {"fileObject": {"@id": TAR_INDEX}}
    fields = [{"@type": "cr:Field", "@id": f"designs/{name}", "name": name, "dataType": kind,
               "description": (f"output.json {name} [{OUTPUT_UNITS[name]}]" if name in OUTPUT_UNITS
                               else f"column {name}"),
               "source": {**where, "extract": {"column": name}}} for name, kind in columns]
    return {
        "@context": CROISSANT_CONTEXT, "@type": "sc:Dataset", "conformsTo": "http://mlcommons.org/croissant/1.0",
        "name": f"aircraftverse-designs-{manifest.format}",
        "description": (f"{manifest.designs} procedurally generated electric UAV designs in the AircraftVerse format, "
                        f"exported as {'Parquet tables' if manifest.format == HF else 'WebDataset tar shards'}: "
                        "design trees, sequences, netlists, point clouds, trim tables and performance metrics."),
        **croissant_provenance(),
        "distribution": distribution,
        "recordSet": [{"@type": "cr:RecordSet", "@id": "designs", "name": "designs",
                       "description": "one record per design", "field": fields}],
    }

