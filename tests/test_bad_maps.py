"""Bad-input corpus, map files: malformed text, Moving AI, PGM, ROS YAML and image maps, each run
through the real CLI (``eadfa plan``). The contract each case is held to is in
``bad_input_corpus.py``; bad configs, options and output paths are in ``test_bad_inputs.py``.
"""

from __future__ import annotations

import pytest
from bad_input_corpus import (
    DIR,
    OK_TXT,
    ROOT_SKIP,
    G,
    S,
    Unreadable,
    as_params,
    check_bad_input,
    check_table,
    mai,
    plan,
    run_cases,
)


def pgm(w=5, h=3, maxval=255, pix: bytes | None = None, magic=b"P5") -> bytes:
    if pix is None:
        pix = bytes([254]) * (w * h)
    return magic + f"\n{w} {h}\n{maxval}\n".encode() + pix


def ros(image="m.pgm", resolution="1.0", origin="[0.0, 0.0, 0.0]", drop=(), **extra) -> str:
    doc = {"image": image, "resolution": resolution, "origin": origin, "negate": "0",
           "occupied_thresh": "0.65", "free_thresh": "0.196", **extra}
    return "".join(f"{k}: {v}\n" for k, v in doc.items() if k not in drop)


def png_bytes(kind: str) -> bytes:
    """5 x 3 PNG, white with a black column 1 (blocked top to bottom), in one of several flavours."""
    import io

    import numpy as np
    from PIL import Image

    a = np.full((3, 5), 255, np.uint8)
    a[:, 1] = 0
    opaque = np.full_like(a, 255)
    img = {
        "L": lambda: Image.fromarray(a),
        "1": lambda: Image.fromarray(a).convert("1"),
        "P": lambda: Image.fromarray(a).convert("P"),
        "LA": lambda: Image.fromarray(np.stack([a, opaque], -1), "LA"),
        "RGBA": lambda: Image.fromarray(np.stack([a, a, a, opaque], -1), "RGBA"),
        "I16": lambda: Image.fromarray(a.astype(np.uint16) * 257),
    }[kind]()
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


OK_PGM = pgm()

# (id, files, argv, exit code, regex for the one stderr line after "eadfa: error: ")
CASES = [
    # -- text maps -----------------------------------------------------------------------------
    ("text-empty", {"m.txt": ""}, plan("m.txt"), 2, r"m\.txt: empty map file"),
    ("text-blank-lines", {"m.txt": "\n   \n\t\n\n"}, plan("m.txt"), 2, r"m\.txt: empty map file"),
    ("text-ragged", {"m.txt": ".....\n...\n.....\n"}, plan("m.txt"), 2, r"m\.txt: line 2 has 3 cells.*ragged"),
    ("text-unknown-char", {"m.txt": ".....\n..x..\n.....\n"}, plan("m.txt"), 2,
     r"m\.txt: line 2 column 3: unknown cell character 'x'"),
    ("text-binary-junk", {"m.txt": bytes(range(256)) + b"\x00\xff\x00" * 7}, plan("m.txt"), 2,
     r"m\.txt: binary data"),
    ("text-not-utf8", {"m.txt": b".....\n..\xe9..\n"}, plan("m.txt"), 2, r"m\.txt: not UTF-8"),
    ("text-no-free-cell", {"m.txt": "#####\n11111\n#####\n"}, plan("m.txt"), 2, r"m\.txt: map has no free cell"),
    ("text-blank-line-inside", {"m.txt": ".....\n\n.....\n"}, plan("m.txt"), 2, r"m\.txt: line 2 is blank"),
    ("text-is-directory", {"m.txt": DIR}, plan("m.txt"), 2, r"m\.txt: is a directory"),
    ("map-dir-positional", {"d.map": DIR}, ["plan", "d.map", "--start", S, "--goal", G], 2,
     r"d\.map: is a directory"),
    ("map-missing", {}, plan("nope.txt"), 2, r"nope\.txt: no such file"),
    pytest.param("map-unreadable", {"m.txt": Unreadable(OK_TXT)}, plan("m.txt"), 2, r"m\.txt: cannot read",
                 marks=ROOT_SKIP, id="map-unreadable"),
    ("map-too-many-cells", {"m.txt": OK_TXT}, plan("m.txt", "--set", "map.max_cells=10"), 2,
     r"m\.txt: 5x3 = 15 cells exceeds the limit of 10"),
    # -- Moving AI .map --------------------------------------------------------------------------
    ("mai-wrong-type", {"m.map": mai(type_="tile")}, plan("m.map"), 2, r"m\.map: unsupported map type 'tile'"),
    ("mai-missing-height", {"m.map": mai(height=None)}, plan("m.map"), 2, r"m\.map: missing header key 'height'"),
    ("mai-height-mismatch", {"m.map": mai(height="4")}, plan("m.map"), 2,
     r"m\.map: header says height 4 but 3 rows follow"),
    ("mai-width-mismatch", {"m.map": mai(rows=(".....", "....", "....."))}, plan("m.map"), 2,
     r"m\.map: row 1 has 4 cells, header says width 5"),
    ("mai-unknown-terrain", {"m.map": mai(rows=(".....", "..X..", "....."))}, plan("m.map"), 2,
     r"m\.map: row 1 column 2: unknown terrain 'X'"),
    ("mai-missing-map-line", {"m.map": mai(map_line=False)}, plan("m.map"), 2, r"m\.map: missing 'map' line"),
    # -- PGM, bare and through a ROS YAML ---------------------------------------------------------
    ("pgm-truncated", {"m.pgm": OK_PGM[:-4]}, plan("m.pgm"), 2, r"m\.pgm: truncated PGM: 11 of 15 pixels"),
    ("pgm-wrong-magic", {"m.pgm": pgm(magic=b"P6")}, plan("m.pgm"), 2, r"m\.pgm: not a PGM image \(magic b'P6'"),
    ("pgm-16bit", {"m.pgm": pgm(maxval=65535, pix=b"\xff\xfe" * 15)}, plan("m.pgm"), 2,
     r"m\.pgm: 16-bit PGM \(maxval 65535\)"),
    ("pgm-ascii-bad-pixel", {"m.pgm": b"P2\n5 3\n255\n" + b"255 " * 7 + b"x " + b"255 " * 7},
     plan("m.pgm"), 2, r"m\.pgm: .*pixel 8.*'x'"),
    ("pgm-pixel-above-maxval", {"m.pgm": b"P2\n5 3\n255\n" + b"255 " * 7 + b"300 " + b"255 " * 7},
     plan("m.pgm"), 2, r"m\.pgm: pixel value 300 exceeds maxval 255"),
    ("ros-pgm-truncated", {"m.yaml": ros(), "m.pgm": OK_PGM[:-4]}, plan("m.yaml"), 2,
     r"m\.pgm: truncated PGM: 11 of 15 pixels"),
    ("ros-pgm-wrong-magic", {"m.yaml": ros(), "m.pgm": b"GIF89a" + bytes(40)}, plan("m.yaml"), 2,
     r"m\.pgm: not a PGM image"),
    ("ros-pgm-16bit", {"m.yaml": ros(), "m.pgm": pgm(maxval=65535, pix=b"\xff\xfe" * 15)}, plan("m.yaml"), 2,
     r"m\.pgm: 16-bit PGM"),
    # -- ROS map_server YAML -----------------------------------------------------------------------
    ("ros-missing-image", {"m.yaml": ros(drop=("image",)), "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: missing key 'image'"),
    ("ros-missing-resolution", {"m.yaml": ros(drop=("resolution",)), "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: missing key 'resolution'"),
    ("ros-resolution-zero", {"m.yaml": ros(resolution="0"), "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: resolution must be a number >= 1e-6 m, got 0"),
    ("ros-resolution-negative", {"m.yaml": ros(resolution="-0.05"), "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: resolution must be a number >= 1e-6 m, got -0\.05"),
    ("ros-image-file-missing", {"m.yaml": ros(image="gone.pgm")}, plan("m.yaml"), 2,
     r"m\.yaml: image 'gone\.pgm' not found"),
    ("ros-malformed-yaml", {"m.yaml": "image: m.pgm\nresolution: [1.0\norigin: {\n", "m.pgm": OK_PGM},
     plan("m.yaml"), 2, r"m\.yaml: malformed YAML"),
    ("ros-yaml-list", {"m.yaml": "- image: m.pgm\n- resolution: 1.0\n", "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: expected a YAML mapping"),
    ("ros-origin-yaw", {"m.yaml": ros(origin="[0.0, 0.0, 0.5]"), "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: origin yaw 0\.5 is not supported"),
    ("ros-negate-5", {"m.yaml": ros(negate="5"), "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: negate must be 0 or 1, got 5"),
    ("ros-free-above-occupied", {"m.yaml": ros(free_thresh="0.9"), "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: free_thresh 0\.9 is above occupied_thresh 0\.65"),
    ("ros-unknown-mode", {"m.yaml": ros(mode="fancy"), "m.pgm": OK_PGM}, plan("m.yaml"), 2,
     r"m\.yaml: mode must be trinary, scale or raw, got 'fancy'"),
    # -- other images ------------------------------------------------------------------------------
    ("png-is-text", {"m.png": "this is not a png\n"}, plan("m.png"), 2, r"m\.png: not an image"),
    # every PNG flavour of the walled map must read the same: the wall splits it, exit 3 (exit 0 would
    # mean the wall was read as free, exit 2 "no free cell" that white was read as blocked)
    *[(f"png-flavour-{k}", {"m.png": png_bytes(k)}, plan("m.png", "--optimizers", "none"), 3,
       r"no path from \(0\.5, 0\.5\) to \(4\.5, 2\.5\)") for k in ("L", "1", "LA")],
]


def test_case_table_is_sane():
    check_table(CASES, at_least=40)


@pytest.fixture(scope="module")
def corpus_runs(request, tmp_path_factory):
    return run_cases(request, tmp_path_factory, CASES)


@pytest.mark.parametrize("case_id, files, argv, code, pattern", as_params(CASES))
def test_bad_input(corpus_runs, case_id, files, argv, code, pattern):
    assert case_id in corpus_runs, f"{case_id}: selected but not run"
    check_bad_input(corpus_runs[case_id], code, pattern)
