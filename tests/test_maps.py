"""Loaders: frames (row 0 at the bottom), formats, ROS thresholds and modes, round trips."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, SHARED_DATA, need_shared, needs_shared

from eadfa_cli.errors import MapError
from eadfa_cli.maps import load_map
from eadfa_cli.movingai import read_scen

EXTERNAL = ROOT / "maps" / "external"


def write_pgm(path: Path, img: np.ndarray) -> None:
    h, w = img.shape
    path.write_bytes(f"P5\n# test\n{w} {h}\n255\n".encode() + img.astype(np.uint8).tobytes())


def test_text_map_top_row_first_is_flipped(tmp_path):
    p = tmp_path / "m.txt"
    p.write_text("#..\n...\n..1\n")
    g = load_map(p)
    assert g.shape == (3, 3)
    assert g.occ[2, 0] == 1  # top-left in the file = highest row, column 0
    assert g.occ[0, 2] == 1  # bottom-right in the file = row 0
    assert g.blocked(0, 2) and not g.blocked(1, 1)
    assert g.blocked(-1, 0) and g.blocked(3, 0)  # outside counts as blocked
    assert g.world_to_cell(0.2, 2.9) == (0, 2)


def test_text_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    occ = (rng.random((7, 11)) < 0.3).astype(np.uint8)
    occ[0, 0] = 0
    p = tmp_path / "r.txt"
    p.write_text("\n".join("".join("#" if v else "." for v in row) for row in occ[::-1]) + "\n")
    assert np.array_equal(load_map(p).occ, occ)


def test_image_dark_is_blocked_and_oriented(tmp_path):
    import imageio.v3 as iio

    img = np.full((4, 6), 255, np.uint8)
    img[0, 0] = 0  # top-left pixel
    img[3, 5] = 20  # bottom-right pixel
    p = tmp_path / "m.png"
    iio.imwrite(p, img)
    g = load_map(p, res=0.5, origin=(10.0, -2.0))
    assert g.occ[3, 0] == 1 and g.occ[0, 5] == 1 and g.occ.sum() == 2
    assert g.world_to_cell(10.1, -2.0 + 4 * 0.5 - 0.1) == (0, 3)


def _ros(tmp_path, img, **keys):
    write_pgm(tmp_path / "m.pgm", img)
    doc = {"image": "m.pgm", "resolution": 0.05, "origin": [-1.0, 2.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196, **keys}
    text = "\n".join(f"{k}: {v}" for k, v in doc.items())
    (tmp_path / "m.yaml").write_text(text + "\n")
    return tmp_path / "m.yaml"


def test_ros_trinary_thresholds_origin_and_orientation(tmp_path):
    # one row, top first in the file: black (occupied), white (free), grey 205 (unknown)
    img = np.array([[0, 254, 205], [254, 254, 254]], np.uint8)
    g = load_map(_ros(tmp_path, img))
    assert g.res == 0.05 and g.origin == (-1.0, 2.0)
    assert g.occ[1].tolist() == [1, 0, 1]  # file's top row is the highest row; unknown blocked
    assert g.occ[0].tolist() == [0, 0, 0]
    g2 = load_map(_ros(tmp_path, img), unknown_blocked=False)
    assert g2.occ[1].tolist() == [1, 0, 0]
    # origin is the lower-left pixel's corner: (-1, 2) lies in cell (0, 0)
    assert g.world_to_cell(-1.0 + 0.01, 2.0 + 0.01) == (0, 0)


def test_ros_negate_and_free_thresh(tmp_path):
    img = np.array([[0, 255, 205]], np.uint8)
    g = load_map(_ros(tmp_path, img, negate=1))  # negate: p = v/255, white is occupied
    assert g.occ[0].tolist()[:2] == [0, 1]
    g = load_map(_ros(tmp_path, img, free_thresh=0.25))  # 205 -> p=0.196 < 0.25: free (nav2 depot)
    assert g.occ[0].tolist() == [1, 0, 0]


def test_ros_raw_and_scale_modes(tmp_path):
    img = np.array([[0, 30, 100, 180]], np.uint8)
    g = load_map(_ros(tmp_path, img, mode="raw"), unknown_blocked=False)
    # raw: the value is the occupancy 0..100; > 65 occupied, < 19.6 free, > 100 unknown
    assert g.occ[0].tolist() == [0, 0, 1, 0]
    g = load_map(_ros(tmp_path, np.array([[0, 150, 254]], np.uint8), mode="scale"), unknown_blocked=True)
    # scale: p = (255-150)/255 = 0.41 lies between the thresholds: unknown to a binary planner
    assert g.occ[0].tolist() == [1, 1, 0]


def test_movingai_orientation_and_scen(tmp_path):
    p = tmp_path / "t.map"
    p.write_text("type octile\nheight 2\nwidth 3\nmap\n@..\n..T\n")
    g = load_map(p)
    assert g.occ[1].tolist() == [1, 0, 0] and g.occ[0].tolist() == [0, 0, 1]
    s = tmp_path / "t.map.scen"
    s.write_text("version 1\n0\tt.map\t3\t2\t1\t0\t0\t1\t1.41421356\n")
    (pb,) = read_scen(s)
    assert pb.start == (1, 0) and pb.goal == (0, 1) and pb.optimal == pytest.approx(1.41421356)


def test_movingai_crlf(tmp_path):
    p = tmp_path / "c.map"
    p.write_bytes(b"type octile\r\nheight 1\r\nwidth 2\r\nmap\r\n..\r\n")
    assert load_map(p).shape == (1, 2)


def test_max_cells_guard(tmp_path):
    p = tmp_path / "big.txt"
    p.write_text("\n".join(["." * 50] * 50))
    with pytest.raises(MapError, match="exceeds the limit"):
        load_map(p, max_cells=1000)


def test_bundled_turtlebot_map_loads_in_world_frame():
    g = load_map(EXTERNAL / "turtlebot3_world" / "map.yaml")
    assert g.shape == (384, 384) and g.res == pytest.approx(0.05) and g.origin == (-10.0, -10.0)
    assert 0 < g.occ.mean() < 1


@needs_shared
@pytest.mark.parametrize("name", ["willow_garage/willow-full-0.05.yaml", "nav2_depot/depot.yaml"])
def test_shared_ros_maps_not_flipped(name):
    """The grid's top row (highest y) is the image's first row, as map_server reads it."""
    yaml_path = need_shared(SHARED_DATA / "ros" / name)
    g = load_map(yaml_path, unknown_blocked=False)
    import yaml

    meta = yaml.safe_load(yaml_path.read_text())
    from eadfa_cli.maps import _read_pgm

    pgm = yaml_path.parent / meta["image"]
    img = _read_pgm(pgm, pgm.read_bytes()).astype(float)
    p = (255.0 - img) / 255.0
    expected_top_first = (p > meta["occupied_thresh"]).astype(np.uint8)
    assert np.array_equal(g.occ[::-1], expected_top_first)


def test_map_paths_expand_environment_variables(tmp_path, monkeypatch, cli):
    data = tmp_path / "data"
    data.mkdir()
    (data / "room.txt").write_text("#####\n#...#\n#...#\n#####\n")
    scen = tmp_path / "s.toml"
    scen.write_text('start = [1.5, 1.5]\ngoal = [3.5, 1.5]\n[map]\nfile = "${MY_MAPS}/room.txt"\n')
    monkeypatch.setenv("MY_MAPS", str(data))
    code, out, err = cli("plan", str(scen), "--json")
    assert code == 0 and json.loads(out)["map"]["file"] == str(data / "room.txt")
    monkeypatch.delenv("MY_MAPS")
    code, out, err = cli("plan", str(scen))
    assert code == 2 and out == ""
    assert err.strip() == "eadfa: error: map.file '${MY_MAPS}/room.txt': environment variable MY_MAPS is not set"
