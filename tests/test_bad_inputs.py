"""Bad-input corpus for ``eadfa plan`` and ``eadfa plugins``, run through the real CLI.

Every bad input must give the documented exit code (eadfa_cli/errors.py: 2 usage/config/input
error, 3 planned but no path), exactly one stderr line ``eadfa: error: ...`` naming the offending
file / key / option and the problem, no traceback anywhere, nothing on stdout, and no file left
behind in the working folder (no output, no ``.OUT.png.*.part`` temp file).

The fixture files are generated in ``tmp_path`` by each case; ``CASES`` is the table.
Cases that expose a bug outside the map loaders and io.py are ``xfail(strict=True)``, the reason names the bug.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

# ---------------------------------------------------------------------------------------------
# running the CLI


def _cli_cmd() -> list[str]:
    exe = shutil.which("eadfa")
    if exe:
        return [exe]
    return [sys.executable, "-c", "from eadfa_cli.cli import main; main()"]


CLI = _cli_cmd()


def run_cli(*args: str, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "120", "NO_COLOR": "1"}
    env.pop("EADFA_DEBUG", None)
    return subprocess.run([*CLI, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def snapshot(folder: Path) -> set[str]:
    """Every path below ``folder`` (hidden ones too), relative."""
    out = set()
    for root, dirs, files in os.walk(folder):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(root, n), folder))
    return out


# ---------------------------------------------------------------------------------------------
# fixture builders


class DIR:
    """A directory in place of a file."""


class Unreadable:
    def __init__(self, content: str | bytes):
        self.content = content


def write_files(folder: Path, files: dict) -> None:
    for name, content in files.items():
        p = folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if content is DIR:
            p.mkdir()
            continue
        unreadable = isinstance(content, Unreadable)
        if unreadable:
            content = content.content
        if isinstance(content, str):
            p.write_text(content, encoding="utf-8")
        else:
            p.write_bytes(content)
        if unreadable:
            p.chmod(0)


OK_TXT = ".....\n.....\n.....\n"  # 5 x 3 cells, all free
WALL_TXT = ".#...\n.#...\n.#...\n"  # column 1 blocked top to bottom: left and right never meet
S, G = "0.5,0.5", "4.5,2.5"  # lower-left and upper-right cell centres


def plan(map_file: str, *extra: str, start: str = S, goal: str = G) -> list[str]:
    return ["plan", "--map", map_file, "--start", start, "--goal", goal, *extra]


def mai(type_="octile", height="3", width="5", rows=(".....",) * 3, map_line=True) -> str:
    head = []
    if type_ is not None:
        head.append(f"type {type_}")
    if height is not None:
        head.append(f"height {height}")
    if width is not None:
        head.append(f"width {width}")
    if map_line:
        head.append("map")
    return "\n".join([*head, *rows]) + "\n"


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
OK_MAI = mai()
OK_SCEN = "version 1\n0\tm.map\t5\t3\t0\t0\t4\t2\t4.82842712\n"


def _close_bundled(name: str) -> bool:
    import difflib

    from eadfa_cli.bundled import bundled_scenarios

    return bool(difflib.get_close_matches(name, list(bundled_scenarios()), n=1, cutoff=0.4))


SCEN9_RE = (r"paper-20x20-s9.*did you mean" if _close_bundled("paper-20x20-s9")
            else r"no scenario file or bundled scenario named 'paper-20x20-s9'")

# bugs outside the map loaders and io.py: the case stays in the table, marked xfail(strict=True)
BUG_USAGE = ("cli.py catches click.exceptions.*, but typer>=0.23 raises its vendored typer._click "
             "exceptions: usage errors become 'internal error: ...' with exit 1")
ROOT_SKIP = pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0,
                               reason="running as root: chmod 000 does not stop root reading the file")


def xbug(reason: str):
    return pytest.mark.xfail(reason=reason, strict=True)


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
    # -- scenario files ----------------------------------------------------------------------------
    ("scenario-malformed-toml", {"s.toml": "name = \"x\"\n[robot\nradius = 1\n", "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", S, "--goal", G], 2, r"s\.toml: malformed TOML"),
    ("scenario-unknown-top-key", {"s.toml": "[robto]\nradius = 0.3\n", "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", S, "--goal", G], 2,
     r"s\.toml: robto: unknown key; did you mean 'robot'\?"),
    ("scenario-is-directory", {"s.toml": DIR, "m.txt": OK_TXT},
     ["plan", "s.toml", "--map", "m.txt", "--start", S, "--goal", G], 2, r"s\.toml: is a directory"),
    ("scenario-unknown-name", {"m.txt": OK_TXT},
     ["plan", "paper-20x20-s9", "--map", "m.txt", "--start", S, "--goal", G], 2, SCEN9_RE),
    ("no-map-at-all", {}, ["plan", "--start", S, "--goal", G], 2, r"map\.file is not set"),
    ("no-start", {"m.txt": OK_TXT}, ["plan", "--map", "m.txt", "--goal", G], 2, r"start is not set"),
    # -- --set overrides ---------------------------------------------------------------------------
    ("set-unknown-nested-key", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radiuss=0.3"), 2,
     r"--set robot\.radiuss=0\.3: robot\.radiuss: unknown key; did you mean 'radius'\?"),
    ("set-wrong-type", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=abc"), 2,
     r"--set robot\.radius=abc: robot\.radius: .*valid number.*'abc'"),
    ("set-nan", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=nan"), 2,
     r"--set robot\.radius=nan: robot\.radius: .*finite"),
    ("set-inf", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=inf"), 2,
     r"--set robot\.radius=inf: robot\.radius: .*finite"),
    ("set-negative-radius", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius=-0.4"), 2,
     r"--set robot\.radius=-0\.4: robot\.radius: .*greater than 0"),
    ("set-without-equals", {"m.txt": OK_TXT}, plan("m.txt", "--set", "robot.radius"), 2,
     r"--set: expected dotted\.key=value, got 'robot\.radius'"),
    pytest.param("set-resolution-subnormal", {"m.txt": OK_TXT}, plan("m.txt", "--set", "map.resolution=1e-320"),
                 2, r"map\.resolution", id="set-resolution-subnormal"),
    ("set-inflation-blocks-start", {"m.txt": OK_TXT}, plan("m.txt", "--set", "map.inflation_radius=3"), 2,
     r"start \(0\.5, 0\.5\) lies in blocked cell .*after inflation by 3 m"),
    pytest.param("set-plugin-module-missing", {"m.txt": OK_TXT},
                 plan("m.txt", "--set", 'plugins.modules=["no_such_eadfa_plugin_mod"]'), 2,
                 r"plugins\.modules.*no_such_eadfa_plugin_mod", id="set-plugin-module-missing"),
    # -- --start / --goal --------------------------------------------------------------------------
    ("start-not-a-pair", {"m.txt": OK_TXT}, plan("m.txt", start="1"), 2, r"--start: expected X,Y in metres, got '1'"),
    ("start-letters", {"m.txt": OK_TXT}, plan("m.txt", start="a,b"), 2, r"--start: expected X,Y in metres, got 'a,b'"),
    ("start-nan", {"m.txt": OK_TXT}, plan("m.txt", start="nan,1"), 2, r"--start: coordinates must be finite"),
    ("start-outside-map", {"m.txt": OK_TXT}, plan("m.txt", start="10,1"), 2, r"start \(10, 1\) is outside the map"),
    ("goal-outside-map", {"m.txt": OK_TXT}, plan("m.txt", goal="4.5,3.0"), 2, r"goal \(4\.5, 3\) is outside the map"),
    ("start-in-wall", {"m.txt": WALL_TXT}, plan("m.txt", start="1.5,0.5"), 2, r"start \(1\.5, 0\.5\) lies in blocked cell"),
    ("goal-in-wall", {"m.txt": WALL_TXT}, plan("m.txt", goal="1.5,2.5"), 2, r"goal \(1\.5, 2\.5\) lies in blocked cell"),
    ("unreachable-goal-with-plot", {"m.txt": WALL_TXT}, plan("m.txt", "--plot", "out.png"), 3, r"no path"),
    # -- optimisers and plugins --------------------------------------------------------------------
    ("optimizer-unknown", {"m.txt": OK_TXT}, plan("m.txt", "--optimizers", "once,twise"), 2,
     r"unknown optimizer 'twise'; did you mean 'twice'"),
    ("optimizer-empty-chain", {"m.txt": OK_TXT}, plan("m.txt", "--optimizers", " , "), 2,
     r"--optimizers: empty optimiser chain"),
    pytest.param("instance-plugin-unknown", {"m.txt": OK_TXT},
                 plan("m.txt", "--set", "global_planner.instances.once.plugin=redundant-deletio"), 2,
                 r"global_planner\.instances\.once\.plugin.*'redundant-deletio'.*did you mean 'redundant-deletion'",
                 id="instance-plugin-unknown"),
    ("plugin-param-bad-value", {"m.txt": OK_TXT}, plan("m.txt", "--set", "global_planner.instances.twice.params.step=-1"),
     2, r"global_planner\.instances\.twice\.params\.step: .*greater than 0 \(got -1\)"),
    ("plugin-param-unknown", {"m.txt": OK_TXT}, plan("m.txt", "--set", "global_planner.instances.twice.params.stepp=1"),
     2, r"global_planner\.instances\.twice\.params\.stepp: "),
    ("plugins-unknown-kind", {}, ["plugins", "--kind", "nonsense"], 2, r"--kind: unknown plugin kind 'nonsense'"),
    # -- --scen / --limit --------------------------------------------------------------------------
    ("limit-without-scen", {"m.txt": OK_TXT}, plan("m.txt", "--limit", "3"), 2, r"--limit: --limit only applies with --scen"),
    ("scen-malformed", {"m.map": OK_MAI, "m.map.scen": "0\tm.map\t5\t3\t0\t0\t4\t2\t4.8\n"},
     ["plan", "m.map", "--scen", "m.map.scen"], 2, r"m\.map\.scen: first line must be 'version N'"),
    ("scen-without-map", {"m.map.scen": OK_SCEN}, ["plan", "--scen", "m.map.scen"], 2, r"--scen needs the Moving AI \.map"),
    pytest.param("scen-set-ignored", {"m.map": OK_MAI, "m.map.scen": OK_SCEN},
                 ["plan", "m.map", "--scen", "m.map.scen", "--set", "robto.radius=1"], 2, r"robto",
                 id="scen-set-ignored"),
    # -- --plot ------------------------------------------------------------------------------------
    ("plot-missing-folder", {"m.txt": OK_TXT}, plan("m.txt", "--plot", "nodir/out.png"), 2,
     r"nodir/out\.png: --plot folder 'nodir' does not exist"),
    ("plot-is-directory", {"m.txt": OK_TXT, "out.png": DIR}, plan("m.txt", "--plot", "out.png"), 2,
     r"out\.png: --plot path is a directory"),
    ("plot-parent-is-file", {"m.txt": OK_TXT}, plan("m.txt", "--plot", "m.txt/out.png"), 2,
     r"m\.txt/out\.png: --plot folder 'm\.txt' is not a folder"),
    ("plot-with-bad-map", {"m.txt": ".....\n..x..\n"}, plan("m.txt", "--plot", "out.png"), 2, r"m\.txt: line 2"),
    pytest.param("plot-empty-path", {"m.txt": OK_TXT}, plan("m.txt", "--plot", ""), 2, r"--plot",
                 id="plot-empty-path"),
    # -- usage errors (click/typer) ----------------------------------------------------------------
    pytest.param("usage-unknown-option", {}, ["plan", "--bogus"], 2, r"No such option: --bogus",
                 id="usage-unknown-option"),
    pytest.param("usage-option-needs-value", {"m.txt": OK_TXT}, ["plan", "--map", "m.txt", "--start"], 2,
                 r"--start.* requires an argument", id="usage-option-needs-value"),
    pytest.param("usage-limit-zero", {"m.map": OK_MAI, "m.map.scen": OK_SCEN},
                 ["plan", "m.map", "--scen", "m.map.scen", "--limit", "0"], 2, r"--limit",
                 id="usage-limit-zero"),
    pytest.param("usage-plugins-unknown-option", {}, ["plugins", "--bogus"], 2, r"No such option: --bogus",
                 id="usage-plugins-unknown-option"),
    # -- simulate / render / sweep -------------------------------------------------------------------
    ("sim-unknown-planner", {}, ["simulate", "paper-20x20-s2", "--planner", "ea-dfa++"], 2,
     r"--planner: unknown planner 'ea-dfa\+\+'; did you mean"),
    ("sim-negative-speed", {}, ["simulate", "paper-20x20-s2", "--set", "robot.v_max=-0.5"], 2,
     r"--set robot.v_max=-0.5: robot.v_max: .*greater than 0"),
    ("sim-negative-accel", {}, ["simulate", "paper-20x20-s2", "--set", "robot.a_v=-1"], 2, r"robot.a_v"),
    ("sim-dt-ge-predict", {}, ["simulate", "paper-20x20-s2", "--set", "local_planner.dt=0.5",
                               "--set", "local_planner.predict_time=0.5"], 2, r"dt 0.5 s must be smaller than predict_time"),
    ("sim-resolution-above-window", {}, ["simulate", "paper-20x20-s2", "--set", "local_planner.w_res_deg=30"], 2,
     r"w_res_deg 30.* larger than the turn window"),
    ("sim-pingpong-zero-speed", {}, ["simulate", "paper-20x20-s2", "--set",
                                     'obstacles=[{kind="pingpong", points=[[8.0, 1.5], [8.0, 7.5]], speed=0.0}]'], 2,
     r"obstacles.0.*needs a speed > 0"),
    ("sim-unknown-weighting", {}, ["simulate", "paper-20x20-s2", "--set", 'local_planner.weighting="adaptive-4"'], 2,
     r"local_planner.weighting: unknown weighting plugin 'adaptive-4'; did you mean"),
    ("sim-gif-missing-dir", {}, ["simulate", "paper-20x20-s2", "--gif", "no/such/dir/run.gif"], 2,
     r"--gif folder 'no/such/dir' does not exist"),
    ("render-not-a-record", {"r.json": "{\"a\": 1}"}, ["render", "r.json", "--step", "0"], 2,
     r"r.json: not an eadfa run record"),
    ("render-missing", {}, ["render", "nope.json", "--plot", "p.png"], 2, r"nope.json: no such run record"),
    ("sweep-empty-grid", {"s.toml": 'name = "s"\nscenarios = ["paper-20x20-s2"]\n[grid]\n"local_planner.k_sat" = []\n'},
     ["sweep", "s.toml", "--out", "o"], 2, r"s.toml: grid: .*non-empty list"),
    ("sweep-unknown-key", {"s.toml": 'name = "s"\nscenarios = ["paper-20x20-s2"]\nrunz = 3\n'},
     ["sweep", "s.toml", "--out", "o"], 2, r"s.toml: runz: unknown key; did you mean 'runs'"),
]


def _case_id(case) -> str:
    return case.id if hasattr(case, "id") else case[0]


def test_case_table_is_sane():
    ids = [_case_id(c) for c in CASES]
    assert len(ids) == len(set(ids)), "duplicate case ids"
    assert len(ids) >= 40


def _case_values(case) -> tuple:
    return tuple(case.values) if hasattr(case, "id") else tuple(case)


@pytest.fixture(scope="module")
def corpus_runs(request, tmp_path_factory):
    """Run every selected case once, in parallel (each run is a subprocess of ~0.5-1 s, mostly
    interpreter start-up): {case id: (CompletedProcess, files before, files after)}."""
    selected = {item.callspec.params["case_id"] for item in request.session.items
                if getattr(item, "originalname", None) == "test_bad_input" and hasattr(item, "callspec")}
    is_root = hasattr(os, "geteuid") and os.geteuid() == 0
    jobs = []
    for case in CASES:
        case_id, files, argv, _code, _pattern = _case_values(case)
        if case_id not in selected or (is_root and any(isinstance(v, Unreadable) for v in files.values())):
            continue
        folder = tmp_path_factory.mktemp(case_id)
        write_files(folder, files)
        jobs.append((case_id, folder, argv))

    def one(job):
        case_id, folder, argv = job
        before = snapshot(folder)
        r = run_cli(*argv, cwd=folder)
        return case_id, (r, before, snapshot(folder))

    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=max(2, min(8, (os.cpu_count() or 2) + 1))) as pool:
        return dict(pool.map(one, jobs))


@pytest.mark.parametrize("case_id, files, argv, code, pattern",
                         [c if hasattr(c, "id") else pytest.param(*c, id=c[0]) for c in CASES])
def test_bad_input(corpus_runs, case_id, files, argv, code, pattern):
    r, before, after = corpus_runs[case_id]
    for stream in (r.stdout, r.stderr):
        assert "Traceback" not in stream, stream
    lines = r.stderr.splitlines()
    assert len(lines) == 1, f"expected one stderr line, got {len(lines)}:\n{r.stderr}"
    line = lines[0]
    assert line.startswith("eadfa: error: "), line
    assert "internal error" not in line, line
    assert re.search(pattern, line[len("eadfa: error: "):]), f"{pattern!r} not found in {line!r}"
    assert r.returncode == code, f"exit {r.returncode}, expected {code}: {line}"
    assert r.stdout == "", f"stdout not empty: {r.stdout!r}"
    assert after == before, f"files appeared/disappeared: +{sorted(after - before)} -{sorted(before - after)}"


# ---------------------------------------------------------------------------------------------
# positive controls


def test_valid_plan_and_plot(tmp_path):
    write_files(tmp_path, {"m.txt": OK_TXT})
    r = run_cli(*plan("m.txt", "--json"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    doc = json.loads(r.stdout)
    assert doc["path"][0] == [0.5, 0.5] and doc["path"][-1] == [4.5, 2.5]

    r = run_cli(*plan("m.txt", "--plot", "out.png"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    out = tmp_path / "out.png"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert snapshot(tmp_path) == {"m.txt", "out.png"}, "temp files left behind"
    # the plot gets the usual permissions (umask), not mkstemp's 0600
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask
