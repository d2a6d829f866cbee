"""Bad-input corpus, output paths (issue 15, class 1): every output of every command (``--out``,
``--plot``, ``--gif``, ``--reproduction``, a sweep's or a report's folder and the files in it) is
checked before the work starts. A FIFO, a device, a socket, a directory, a link to one of them, a
link loop, a missing folder: exit 2, one line, and the folder exactly as it was (the snapshot
compares every entry's type, inode, size, modification time and link target).

The cases run in this process (``run_inprocess``): the CLI's own entry point, without an
interpreter start-up each. The contract is ``bad_input_corpus.check_bad_input``.
"""

from __future__ import annotations

import os
import re
import stat
import subprocess

import pytest
from bad_input_corpus import (
    DIR,
    FIFO,
    OK_TXT,
    CharDevice,
    Link,
    Socket,
    check_bad_input,
    check_table,
    plan,
    run_cases_inprocess,
    run_inprocess,
    write_files,
)

SWEEP = 'name = "s"\nscenarios = ["paper-20x20-s1"]\n'
NOT_REGULAR = r"not a regular file: refused"

# a bad output target: (name, files to make, the path to give, regex of the error)
TARGETS = [
    ("fifo", {"@": FIFO}, "@", r"@: OPT path is a FIFO \(named pipe\), " + NOT_REGULAR),
    ("chardev", {"@": CharDevice}, "@", r"@: OPT path is a character device, " + NOT_REGULAR),
    ("socket", {"@": Socket}, "@", r"@: OPT path is a socket, " + NOT_REGULAR),
    ("link-to-fifo", {"@": Link("t2"), "t2": FIFO}, "@", r"@: OPT path is a FIFO"),
    ("link-to-chardev", {"@": Link("t2"), "t2": CharDevice}, "@", r"@: OPT path is a character device"),
    ("link-chain-to-fifo", {"@": Link("l2"), "l2": Link("t2"), "t2": FIFO}, "@", r"@: OPT path is a FIFO"),
    ("link-loop", {"@": Link("l2"), "l2": Link("@")}, "@", r"@: OPT path is a symbolic link that cannot be resolved"),
    ("link-self", {"@": Link("@")}, "@", r"@: OPT path is a symbolic link that cannot be resolved"),
    ("link-dangling-no-folder", {"@": Link("nodir/t2")}, "@", r"@: OPT folder '.*nodir' \(where the link points\) "
                                                               r"does not exist"),
    ("directory", {"@": DIR}, "@", r"@: OPT path is a directory"),
    ("link-to-directory", {"@": Link("d"), "d": DIR}, "@", r"@: OPT path is a directory"),
    ("missing-folder", {}, "nodir/@", r"nodir/@: OPT folder 'nodir' does not exist"),
    ("parent-is-file", {"f": "x"}, "f/@", r"f/@: OPT folder 'f' is not a folder"),
    ("parent-is-fifo", {"f": FIFO}, "f/@", r"f/@: OPT folder 'f' is not a folder"),
    ("trailing-slash", {}, "@/", r"@/: OPT path names no file"),
    ("dot-dot", {}, "..", r"\.\.: OPT path"),
    ("empty", {}, "", r"'': OPT path is empty"),
]

# a command with one output option: (name, files, argv before the path, option, file extension)
OUTPUTS = [
    ("sim-out", {}, ["simulate", "paper-20x20-s1", "--out"], "--out", ".json"),
    ("sim-plot", {}, ["simulate", "paper-20x20-s1", "--plot"], "--plot", ".png"),
    ("sim-gif", {}, ["simulate", "paper-20x20-s1", "--gif"], "--gif", ".gif"),
    ("render-plot", {"r.json": "{}"}, ["render", "r.json", "--plot"], "--plot", ".png"),
    ("render-gif", {"r.json": "{}"}, ["render", "r.json", "--gif"], "--gif", ".gif"),
    ("plan-plot", {"m.txt": OK_TXT}, plan("m.txt", "--plot"), "--plot", ".png"),
    ("report-reproduction", {"d": DIR}, ["report", "d", "--reproduction"], "--reproduction", ".md"),
]


def _path_case(out_id, out_files, argv, opt, ext, target):
    """A case of ``target`` (its files and path name ``@`` for the output) given to ``opt``."""
    tid, files, path, pattern = target
    name = "out" + ext
    files = {(name if k == "@" else k): (Link(name) if isinstance(v, Link) and v.target == "@" else v)
             for k, v in files.items()}
    pattern = pattern.replace("@", re.escape(name)).replace("OPT", opt)
    return (f"{out_id}-{tid}", {**out_files, **files}, [*argv, path.replace("@", name)], 2, pattern)


CASES = [_path_case(*o, t) for o in OUTPUTS for t in TARGETS]

# folders of outputs: a sweep's --out, a report's DIR, scenes generate --out, and the files in them
FOLDER_CASES = [
    ("sweep-out-fifo", {"s.toml": SWEEP, "o": FIFO}, ["sweep", "s.toml", "--out", "o"], 2,
     r"o: --out must be a folder, not a FIFO"),
    ("sweep-out-chardev", {"s.toml": SWEEP, "o": CharDevice}, ["sweep", "s.toml", "--out", "o"], 2,
     r"o: --out must be a folder, not a character device"),
    ("sweep-out-socket", {"s.toml": SWEEP, "o": Socket}, ["sweep", "s.toml", "--out", "o"], 2,
     r"o: --out must be a folder, not a socket"),
    ("sweep-out-file", {"s.toml": SWEEP, "o": "x"}, ["sweep", "s.toml", "--out", "o"], 2,
     r"o: --out must be a folder, not a file"),
    ("sweep-out-link-to-fifo", {"s.toml": SWEEP, "o": Link("p"), "p": FIFO}, ["sweep", "s.toml", "--out", "o"], 2,
     r"o: --out must be a folder, not a FIFO"),
    ("sweep-out-link-loop", {"s.toml": SWEEP, "o": Link("o2"), "o2": Link("o")}, ["sweep", "s.toml", "--out", "o"],
     2, r"o: --out cannot be examined"),
    ("sweep-out-under-file", {"s.toml": SWEEP, "f": "x"}, ["sweep", "s.toml", "--out", "f/o"], 2,
     r"f/o: --out: 'f' is not a folder"),
    ("sweep-runs-jsonl-fifo", {"s.toml": SWEEP, "o/runs.jsonl": FIFO}, ["sweep", "s.toml", "--out", "o"], 2,
     r"o/runs\.jsonl: sweep output path is a FIFO"),
    ("sweep-runs-jsonl-dir", {"s.toml": SWEEP, "o/runs.jsonl": DIR}, ["sweep", "s.toml", "--out", "o"], 2,
     r"o/runs\.jsonl: sweep output path is a directory"),
    ("sweep-sweep-json-chardev", {"s.toml": SWEEP, "o/sweep.json": CharDevice}, ["sweep", "s.toml", "--out", "o"],
     2, r"o/sweep\.json: sweep output path is a character device"),
    ("sweep-cells-json-link-to-fifo", {"s.toml": SWEEP, "o/cells.json": Link("p"), "o/p": FIFO},
     ["sweep", "s.toml", "--out", "o"], 2, r"o/cells\.json: sweep output path is a FIFO"),
    ("sweep-runs-jsonl-resume-fifo", {"s.toml": SWEEP, "o/runs.jsonl": FIFO},
     ["sweep", "s.toml", "--out", "o", "--resume"], 2, r"o/runs\.jsonl: sweep output path is a FIFO"),
    ("sweep-report-md-fifo", {"s.toml": SWEEP, "o/report.md": FIFO}, ["sweep", "s.toml", "--out", "o", "--report"],
     2, r"o/report\.md: sweep output path is a FIFO"),
    ("sweep-verdicts-chardev", {"s.toml": SWEEP, "o/verdicts.json": CharDevice},
     ["sweep", "s.toml", "--out", "o", "--report"], 2, r"o/verdicts\.json: sweep output path is a character device"),
    ("report-dir-fifo", {"d": FIFO}, ["report", "d"], 2, r"d: is not a folder"),
    ("report-dir-missing", {}, ["report", "d"], 2, r"d: no such sweep folder"),
    ("report-md-fifo", {"d/report.md": FIFO}, ["report", "d"], 2, r"d/report\.md: report output path is a FIFO"),
    ("report-md-link-to-chardev", {"d/report.md": Link("n"), "d/n": CharDevice}, ["report", "d"], 2,
     r"d/report\.md: report output path is a character device"),
    ("report-verdicts-socket", {"d/verdicts.json": Socket}, ["report", "d"], 2,
     r"d/verdicts\.json: report output path is a socket"),
    ("report-second-dir-bad", {"d/x": "x", "e/report.md": FIFO}, ["report", "d", "e"], 2,
     r"e/report\.md: report output path is a FIFO"),
    ("scenes-out-fifo", {"o": FIFO}, ["scenes", "generate", "--kind", "clutter", "--out", "o"], 2,
     r"o: --out must be a folder, not a FIFO"),
    ("scenes-index-chardev", {"o/index.json": CharDevice}, ["scenes", "generate", "--kind", "clutter", "--out", "o"],
     2, r"index\.json exists"),
]

ALL = CASES + FOLDER_CASES
ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


def test_case_table_is_sane():
    check_table(ALL, at_least=130)


@pytest.fixture(scope="module")
def corpus_runs(tmp_path_factory):
    # mknod needs root; without it, the device cases are left out (and skip below)
    cases = [c for c in ALL if ROOT or not any(v is CharDevice for v in c[1].values())]
    return run_cases_inprocess(tmp_path_factory, cases)


@pytest.mark.parametrize("case_id, files, argv, code, pattern", [pytest.param(*c, id=c[0]) for c in ALL])
def test_bad_output(corpus_runs, case_id, files, argv, code, pattern):
    if case_id not in corpus_runs:
        pytest.skip("mknod needs root")
    check_bad_input(corpus_runs[case_id], code, pattern)


# ---------------------------------------------------------------------------------------------
# what is allowed: a link to a regular file is written through; stale parts are removed


def test_plot_through_a_symlink_replaces_its_target_and_keeps_the_link(tmp_path):
    write_files(tmp_path, {"m.txt": OK_TXT, "real.png": "old", "link.png": Link("real.png"),
                           "dangling.png": Link("sub/new.png"), "sub": DIR})
    for name in ("link.png", "dangling.png"):
        r = run_inprocess(plan("m.txt", "-q", "--plot", name), tmp_path)
        assert r.returncode == 0, r.stderr
    assert os.readlink(tmp_path / "link.png") == "real.png"
    assert (tmp_path / "real.png").read_bytes()[:4] == b"\x89PNG"
    assert os.readlink(tmp_path / "dangling.png") == "sub/new.png"
    assert (tmp_path / "sub" / "new.png").read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling.png", "link.png", "m.txt", "real.png", "sub"]


def test_a_target_replaced_by_a_fifo_meanwhile_is_not_renamed_over(tmp_path):
    from eadfa_cli.errors import InputFileError
    from eadfa_cli.io import atomic_path

    target = tmp_path / "out.json"
    with pytest.raises(InputFileError, match="became a FIFO"), atomic_path(target) as tmp:
        tmp.write_text("{}")
        os.mkfifo(target)
    assert stat.S_ISFIFO(os.lstat(target).st_mode)
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_stale_parts_of_a_dead_process_are_removed_and_live_ones_kept(tmp_path):
    from eadfa_cli.io import atomic_write_text

    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = tmp_path / f".run.json.eadfa{dead.pid}-abc123.part.json"
    live = tmp_path / f".run.json.eadfa{os.getppid()}-def456.part.json"
    other = tmp_path / ".notes.part"  # not named by eadfa: never touched
    for p in (stale, live, other):
        p.write_text("half")
    atomic_write_text(tmp_path / "x.json", "{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, other.name, "x.json"])
