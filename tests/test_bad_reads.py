"""Unbounded reads and numbers (issue 15, class 3): endless streams and huge sparse files in place
of maps and configs, small files announcing huge images, YAML alias bombs, deep nesting, and
numbers that would make a run unbounded in memory or time. Each is refused from a size, a header
or a range, before the expensive work: exit 2, one line, nothing left behind.

An endless stream is a FIFO a writer thread keeps full (``Feed``), never /dev/zero itself; a huge
file is sparse (``Sparse``: no disk used). The cases run in this process (``run_inprocess``).
"""

from __future__ import annotations

import functools
import struct
import zlib

import pytest
from bad_input_corpus import (
    OK_TXT,
    CharDevice,
    Feed,
    Sparse,
    check_bad_input,
    check_table,
    plan,
    run_cases_inprocess,
)

SMALL = ("--set", "map.max_cells=1000")  # a map-file cap of 16 * 1000 + 1 MiB bytes
LIMIT_1000 = 16 * 1000 + (1 << 20)
GB = 1 << 30


@functools.lru_cache
def png(width: int, height: int) -> bytes:
    """A valid 1-bit white PNG of width x height, compressed (12000 x 12000 is ~18 kB)."""
    row = b"\x00" + b"\xff" * ((width + 7) // 8)
    comp = zlib.compressobj(9)
    idat = b"".join(comp.compress(row) for _ in range(height)) + comp.flush()

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 1, 0, 0, 0, 0))
            + chunk(b"IDAT", idat) + chunk(b"IEND", b""))


def bmp_header(width: int, height: int) -> bytes:
    """A BMP whose header says width x height (24-bit), with a few bytes of pixels."""
    info = struct.pack("<IiiHHIIiiII", 40, width, height, 1, 24, 0, 0, 2835, 2835, 0, 0)
    return b"BM" + struct.pack("<IHHI", 14 + 40 + 12, 0, 0, 54) + info + b"\0" * 12


def billion_laughs(levels: int = 9) -> str:
    lines = ['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        prev, cur = chr(ord("a") + i - 1), chr(ord("a") + i)
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 10) + "]")
    return "\n".join(lines) + "\n"


def ros_yaml(image: str) -> str:
    return f"image: {image}\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n" \
           "free_thresh: 0.196\n"


def bad_set(cid, item, pattern):
    return (cid, {"m.txt": OK_TXT}, plan("m.txt", "--set", item), 2, pattern)


DEEP_JSON = "[" * 100_000 + "]" * 100_000
CASES = [
    # -- endless streams and huge files as maps --------------------------------------------------
    ("map-text-endless-stream", {"m.txt": Feed()}, plan("m.txt", *SMALL), 2,
     rf"m\.txt: more than the {LIMIT_1000}-byte limit of a map file \(a FIFO \(named pipe\)\)"),
    ("map-movingai-endless-stream", {"m.map": Feed(b"@" * 4096)}, plan("m.map", *SMALL), 2,
     r"m\.map: more than the \d+-byte limit of a map file"),
    ("map-pgm-endless-stream", {"m.pgm": Feed(b"P5\n5 3\n255\n" + b"\0" * 65536)}, plan("m.pgm", *SMALL), 2,
     r"m\.pgm: more than the \d+-byte limit"),
    ("map-ros-image-endless-stream", {"m.yaml": ros_yaml("m.pgm"), "m.pgm": Feed()}, plan("m.yaml", *SMALL), 2,
     r"m\.pgm: more than the \d+-byte limit of a map file"),
    ("map-ros-image-is-a-device", {"m.yaml": ros_yaml("m.png"), "m.png": CharDevice}, plan("m.yaml"), 2,
     r"m\.png: not an image"),
    ("map-ros-yaml-endless-stream", {"m.yaml": Feed(b"# " * 32768)}, plan("m.yaml"), 2,
     r"m\.yaml: more than the 67108864-byte limit"),
    ("map-text-sparse-4gb", {"m.txt": Sparse(4 * GB, b".....\n")}, plan("m.txt"), 2,
     r"m\.txt: 4294967296 bytes is larger than the 800000000-byte limit|m\.txt: 4294967296 bytes is larger"),
    ("map-text-sparse-over-small-cap", {"m.txt": Sparse(LIMIT_1000 + 1, b".....\n")}, plan("m.txt", *SMALL), 2,
     rf"m\.txt: {LIMIT_1000 + 1} bytes is larger than the {LIMIT_1000}-byte limit of a map file"),
    ("map-png-sparse-2gb", {"m.png": Sparse(2 * GB, png(5, 3))}, plan("m.png", *SMALL), 2,
     r"m\.png: 2147483648 bytes is larger than"),
    ("map-movingai-sparse-2gb", {"m.map": Sparse(2 * GB, b"type octile\n")}, plan("m.map", *SMALL), 2,
     r"m\.map: 2147483648 bytes is larger"),
    ("map-ros-yaml-sparse-1gb", {"m.yaml": Sparse(GB, b"image: m.pgm\n")}, plan("m.yaml"), 2,
     r"m\.yaml: 1073741824 bytes is larger than the 67108864-byte limit"),
    # -- headers announcing more cells than map.max_cells ------------------------------------------
    ("map-png-12000-squared", {"m.png": png(12000, 12000)}, plan("m.png"), 2,
     r"m\.png: 12000x12000 = 144000000 cells exceeds the limit of 50000000"),
    ("map-png-over-small-cap", {"m.png": png(40, 30)}, plan("m.png", *SMALL), 2,
     r"m\.png: 40x30 = 1200 cells exceeds the limit of 1000"),
    ("map-png-header-lies", {"m.png": png(5, 3)[:16] + struct.pack(">II", 100000, 100000) + png(5, 3)[24:]},
     plan("m.png"), 2, r"m\.png: 100000x100000 = 10000000000 cells exceeds the limit"),
    ("map-bmp-header-huge", {"m.bmp": bmp_header(50000, 50000)}, plan("m.bmp"), 2,
     r"m\.bmp: 50000x50000 = 2500000000 cells exceeds the limit"),
    ("map-pgm-header-huge", {"m.pgm": b"P5\n100000 100000\n255\n" + b"\xfe" * 15}, plan("m.pgm"), 2,
     r"m\.pgm: 100000x100000 = 10000000000 cells exceeds the limit"),
    ("map-pgm-ascii-header-huge", {"m.pgm": b"P2\n60000 60000\n255\n254 254\n"}, plan("m.pgm"), 2,
     r"m\.pgm: 60000x60000 = 3600000000 cells exceeds"),
    ("map-ros-png-huge", {"m.yaml": ros_yaml("m.png"), "m.png": png(12000, 12000)}, plan("m.yaml"), 2,
     r"m\.png: 12000x12000 = 144000000 cells exceeds"),
    ("map-movingai-header-huge", {"m.map": "type octile\nheight 100000\nwidth 100000\nmap\n.\n"}, plan("m.map"), 2,
     r"m\.map: 100000x100000 = 10000000000 cells exceeds"),
    # -- YAML alias bombs and deep nesting ---------------------------------------------------------
    ("ros-yaml-billion-laughs", {"m.yaml": ros_yaml("m.pgm") + billion_laughs()}, plan("m.yaml"), 2,
     r"m\.yaml: YAML aliases expand the document to more than 100000 nodes \(an alias bomb\?\)"),
    ("scenario-yaml-billion-laughs", {"s.yaml": billion_laughs(), "m.txt": OK_TXT},
     ["plan", "s.yaml", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.yaml: YAML aliases expand the document to more than 100000 nodes"),
    ("sweep-yaml-billion-laughs", {"s.yaml": billion_laughs()}, ["sweep", "s.yaml", "--out", "o"], 2,
     r"s\.yaml: YAML aliases expand the document to more than 100000 nodes"),
    ("scenario-json-100000-deep", {"s.json": DEEP_JSON, "m.txt": OK_TXT},
     ["plan", "s.json", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.json: (JSON nested too deep|top level must be)"),
    ("scenario-json-deep-table", {"s.json": '{"a":' * 5000 + "1" + "}" * 5000, "m.txt": OK_TXT},
     ["plan", "s.json", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.json: JSON nested (too deep|deeper than 32 levels)"),
    ("scenario-json-40-deep", {"s.json": '{"a":' * 40 + "1" + "}" * 40, "m.txt": OK_TXT},
     ["plan", "s.json", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.json: JSON nested deeper than 32 levels"),
    ("scenario-toml-deep-array", {"s.toml": "a = " + "[" * 5000 + "]" * 5000 + "\n", "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.toml: TOML nested (too deep|deeper than 32 levels)"),
    ("scenario-yaml-deep", {"s.yaml": "a: " + "[" * 1200 + "]" * 1200 + "\n", "m.txt": OK_TXT},
     ["plan", "s.yaml", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.yaml: YAML nested (too deep|deeper than 32 levels)"),
    ("sweep-json-deep", {"s.json": DEEP_JSON}, ["sweep", "s.json", "--out", "o"], 2, r"s\.json: JSON nested"),
    ("set-deep-value", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=" + "[" * 100 + "]" * 100), 2,
     r"--set robot\.radius: value nested deeper than 32 levels"),
    ("set-very-deep-value", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=" + "[" * 50000 + "]" * 50000),
     2, r"--set robot\.radius: value nested deeper than 32 levels"),
    # -- config files too large ----------------------------------------------------------------------
    ("scenario-sparse-1gb", {"s.toml": Sparse(GB, b"# x\n"), "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.toml: 1073741824 bytes is larger than the 16777216-byte limit of a config file"),
    ("scenario-endless-stream", {"s.toml": Feed(b"#" * 65536), "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", "0.5,0.5", "--goal", "4.5,2.5"], 2,
     r"s\.toml: more than the 16777216-byte limit of a config file \(a FIFO"),
    ("sweep-sparse-1gb", {"s.toml": Sparse(GB)}, ["sweep", "s.toml", "--out", "o"], 2,
     r"s\.toml: 1073741824 bytes is larger than the 16777216-byte limit"),
    # -- numbers that would make a run unbounded ------------------------------------------------------
    bad_set("v-res-1e-9", "local_planner.v_res=1e-9", r"local_planner\.v_res: .*greater than or equal to 0\.0001"),
    bad_set("w-res-1e-300", "local_planner.w_res_deg=1e-300", r"local_planner\.w_res_deg: .*greater than or equal"),
    bad_set("radius-1e308", "robot.radius=1e308", r"--set robot\.radius=1e308: robot\.radius: .*less than or equal"),
    bad_set("clearance-cap-1e308", "local_planner.clearance_cap=1e308", r"local_planner\.clearance_cap: .*less than"),
    bad_set("max-time-1e308", "sim.max_time=1e308", r"--set sim\.max_time=1e308: sim\.max_time: .*less than"),
    bad_set("max-time-over-step-cap", "sim.max_time=200000",
            r"--set sim\.max_time=200000: sim\.max_time 200000 s is 2e\+06 control steps of local_planner\.dt 0\.1 s, more than the limit"),
    bad_set("dt-tiny", "local_planner.dt=1e-300", r"(larger than the turn window|control steps)"),
    ("rollout-work", {"m.txt": OK_TXT}, plan("m.txt", "--set", "local_planner.v_samples=1001", "--set",
                                               "local_planner.w_samples=2001"), 2,
     r"local_planner: up to 1001 x 2001 candidates x 30 rollout steps \(predict_time / dt\) = 6\.01e\+07 per control "
     r"step, more than the limit of 5e\+07"),
    ("rollout-work-long-horizon", {"m.txt": OK_TXT}, plan("m.txt", "--set", "local_planner.predict_time=30", "--set",
                                                          "local_planner.v_samples=1001", "--set",
                                                          "local_planner.w_samples=201"), 2,
     r"1001 x 201 candidates x 300 rollout steps"),
    bad_set("obstacle-velocity-1e308", 'obstacles=[{kind="linear", start=[1, 1], velocity=[1e308, 0]}]',
            r"obstacles\.0\.velocity: velocity components must be finite numbers within \+-1000 m/s"),
    bad_set("obstacle-speed-1e308", 'obstacles=[{kind="pingpong", points=[[1, 1], [2, 1]], speed=1e308}]',
            r"obstacles\.0\.speed: .*less than or equal to 1000"),
    bad_set("obstacle-size-1e308", 'obstacles=[{kind="linear", start=[1, 1], velocity=[0, 0], size=1e308}]',
            r"obstacles\.0\.size"),
    bad_set("obstacle-start-1e308", 'obstacles=[{kind="linear", start=[1e308, 1], velocity=[0, 0]}]',
            r"obstacles\.0\.start: start coordinates must be finite numbers within"),
    bad_set("obstacle-points-1e308", 'obstacles=[{kind="pingpong", points=[[1, 1], [1e300, 1]], speed=1}]',
            r"obstacles\.0\.points: points coordinates"),
    bad_set("obstacle-start-time-1e308", 'obstacles=[{kind="linear", start=[1, 1], velocity=[0, 0], '
            'start_time=1e308}]', r"obstacles\.0\.start_time"),
    bad_set("origin-1e308", "map.origin=[1e308, 0]", r"map\.origin: map\.origin coordinates must be finite"),
    bad_set("footprint-1e308", "robot.footprint=[[-1e308, -1], [1, -1], [1, 1], [-1, 1]]",
            r"robot\.footprint: footprint coordinates must be finite numbers within \+-100"),
    bad_set("max-cells-1e12", "map.max_cells=1000000000000", r"map\.max_cells: .*less than or equal to 1000000000"),
    bad_set("v-max-1e308", "robot.v_max=1e308", r"robot\.v_max: .*less than or equal to 100"),
    bad_set("a-v-1e308", "robot.a_v=1e308", r"robot\.a_v"),
    bad_set("safety-distance-1e308", "robot.safety_distance=1e308", r"robot\.safety_distance"),
    bad_set("k-sat-1e308", "local_planner.k_sat=1e308", r"local_planner\.k_sat"),
    bad_set("deadlock-time-1e308", "sim.deadlock_time=1e308", r"sim\.deadlock_time"),
    bad_set("jitter-pos-1e308", "sim.jitter_pos=1e308", r"sim\.jitter_pos"),
    bad_set("sensing-noise-1e308", "sim.sensing_noise=1e308", r"sim\.sensing_noise"),
    bad_set("wall-time-1e308", "sim.wall_time_limit=1e308", r"sim\.wall_time_limit"),
    bad_set("max-replans-huge", "local_planner.max_replans=1000000000", r"local_planner\.max_replans"),
    bad_set("seed-2-64", "sim.seed=18446744073709551616", r"sim\.seed"),
    bad_set("heading-1e308", "local_planner.initial_heading_deg=1e308", r"local_planner\.initial_heading_deg"),
    bad_set("boolean-for-number", "robot.radius=true", r"robot\.radius: expected a number, got a boolean"),
    ("goal-1e308", {"m.txt": OK_TXT}, plan("m.txt", goal="1e308,1"), 2, r"goal|coordinates"),
]


def test_case_table_is_sane():
    check_table(CASES, at_least=55)


@pytest.fixture(scope="module")
def corpus_runs(tmp_path_factory):
    return run_cases_inprocess(tmp_path_factory, CASES)


@pytest.mark.parametrize("case_id, files, argv, code, pattern", [pytest.param(*c, id=c[0]) for c in CASES])
def test_bad_read(corpus_runs, case_id, files, argv, code, pattern):
    check_bad_input(corpus_runs[case_id], code, pattern)


def test_a_few_aliases_are_still_fine(tmp_path):
    from eadfa_cli.io import load_yaml

    doc = load_yaml("base: &b {radius: 0.3}\nrobot: *b\nother: *b\n")
    assert doc["robot"] == doc["other"] == {"radius": 0.3}


def test_the_png_header_is_read_without_decoding():
    from pathlib import Path

    from eadfa_cli.maps import _image_size

    assert _image_size(Path("m.png"), png(12000, 12000)) == (12000, 12000)
    assert _image_size(Path("m.bmp"), bmp_header(321, 123)) == (321, 123)
