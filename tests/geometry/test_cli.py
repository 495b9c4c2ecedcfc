"""``aircraftverse cad`` and ``aircraftverse render``."""

from __future__ import annotations

import json

import numpy as np

from georef import REFERENCE, needs_shared


@needs_shared
def test_cad_and_render(tmp_path):
    from aircraftverse.cli import main

    out = tmp_path / "cad"
    assert main(["cad", str(REFERENCE / "design_1"), "--out", str(out), "--points", "1000", "--ascii"]) == 0
    assert {p.name for p in out.iterdir()} == {"Geom.stp", "cadfile.stl", "pointCloud.npy", "massprops.json"}
    assert np.load(out / "pointCloud.npy").shape == (1000, 3)
    info = json.loads((out / "massprops.json").read_text())
    assert 3.3 < info["mass_kg"] < 3.6 and len(info["propellers"]) == 4
    assert (out / "cadfile.stl").read_bytes().startswith(b"solid UAV")
    png = tmp_path / "design.png"
    assert main(["render", str(REFERENCE / "design_1" / "design_low_level.json"), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cad_bad_input(tmp_path, capsys):
    from aircraftverse.cli import main

    bad = tmp_path / "x.json"
    bad.write_text("{\"foo\": 1}")
    assert main(["cad", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "error" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
