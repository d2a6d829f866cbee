"""Redraw a saved run (eadfa simulate --out RUN.json) without re-running it, or explain one control step: every candidate's raw and normalised terms, the weights in force, and why it won or lost.

Examples:

  # an animation and a plot of a saved run
  eadfa render run.json --gif run.gif --plot run.png

  # why did it choose that (v, w) at step 120?
  eadfa render run.json --step 120
  eadfa render run.json --step 120 --json

Exit codes: 0 done, 2 bad input.
"""

from __future__ import annotations

from typing import Annotated

import typer

from ..io import finite_json
from ._common import Quiet, Verbose

REASON_SHORT = {"contact along the rollout": "contact", "cannot brake before the obstacle": "braking",
                "above the goal-approach speed cap": "speed cap"}


def render(
    record: Annotated[str, typer.Argument(metavar="RUN", help="A run record written by `eadfa simulate --out`.")],
    gif: Annotated[str | None, typer.Option(metavar="FILE", help="Write an animation of the run: .gif, or .mp4 "
                                                                 "(needs imageio-ffmpeg).")] = None,
    plot: Annotated[str | None, typer.Option(metavar="FILE", help="Write a picture (.png, .svg, .pdf, .jpg): "
                                                                  "trajectory over the map + linear-velocity "
                                                                  "curve.")] = None,
    step: Annotated[int | None, typer.Option(min=0, metavar="N", help="Explain this control step's choice.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="With --step: one JSON object on stdout.")] = False,
    stride: Annotated[int, typer.Option(min=1, metavar="N", help="GIF: every N-th step.")] = 5,
    fps: Annotated[float, typer.Option(min=0.5, max=60, metavar="FPS", help="GIF frames per second.")] = 10.0,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """Redraw a saved run (GIF, plot) or explain one control step's choice."""
    import math

    from ..config import Scenario
    from ..errors import ConfigError
    from ..io import check_output_path
    from ..results import load_run
    from ..world import run_grid
    from ._common import info, is_quiet, prepare_kernels, set_verbosity, wrote

    set_verbosity(quiet, verbose)
    for opt, val in (("--gif", gif), ("--plot", plot)):
        if val is not None:
            check_output_path(val, opt)
    from ..render.formats import animation_format, plot_format

    if plot is not None:
        plot_format(plot, "--plot")
    if gif is not None:
        animation_format(gif, "--gif")
    if gif is None and plot is None and step is None:
        raise ConfigError("nothing to do: give --gif, --plot or --step")
    rec = load_run(record)
    scn = Scenario.model_validate(rec["config"])
    grid = run_grid(scn, rec["map_file"], int(rec["seed"]))
    info(f"run {record}: {scn.name}, planner {rec.get('planner')}, seed {rec['seed']}, "
         f"{len(rec['steps']['t'])} steps; map {rec['map_file']}")
    if gif or step is not None:  # the GIF's candidate rollouts and --step's table run the control step
        from ..warmup import LOOP

        prepare_kernels(("clearance-field", *LOOP))
    if plot:
        from ..render.run import plot_run

        plot_run(rec, grid, plot)
        wrote(plot, "trajectory and speed")
    if gif:
        from ..render.animation import write_animation

        write_animation(rec, scn, grid, gif, stride=stride, fps=fps, progress=not (as_json or is_quiet()))
        wrote(gif, "the animation")
    if step is None:
        return 0
    from ..render.run import explain_step, recovery_at, recovery_note

    dec, ex, _ = explain_step(rec, scn, grid, step)
    rec_ev = recovery_at(rec, step)
    rows = []
    for i in range(len(ex.v)):
        rows.append({"i": i, "v": float(ex.v[i]), "w_deg": math.degrees(float(ex.w[i])),
                     "admissible": bool(ex.admissible[i]), "reason": ex.reason[i],
                     "raw": {k: float(a[i]) for k, a in ex.raw.items()},
                     "normalised": {k: float(a[i]) for k, a in ex.normalised.items()},
                     "G": float(ex.score[i]), "chosen": i == ex.chosen})
    import numpy as np

    weights = {k: float(np.mean(v)) for k, v in ex.weights.items()}
    doc = {"step": step, "t": float(rec["steps"]["t"][step]), "state": list(map(float, (
        rec["steps"]["x"][step], rec["steps"]["y"][step], rec["steps"]["theta"][step]))),
           "weights": weights, "beta": dec.beta, "rho": dec.rho, "chosen": ex.chosen,
           "recorded_choice": {"v": float(rec["steps"]["v"][step]), "w": float(rec["steps"]["w"][step])},
           "candidates": rows}
    if rec_ev is not None:
        doc["recovery"] = {k: rec_ev[k] for k in ("behaviour", "trigger", "t", "t_end", "result")}
    if as_json:
        print(finite_json(doc))
        return 0
    from rich.console import Console
    from rich.table import Table

    t = Table(title=f"step {step} (t = {doc['t']:.1f} s): weights "
                    + ", ".join(f"{k} {v:.4f}" for k, v in weights.items()) + f"; rho = {dec.rho:.3f}")
    names = list(ex.raw)
    short = {"heading": "head", "safety": "safe", "velocity": "vel"}
    for col in ["", "v", "w°/s", *[f"{short.get(n, n)}" for n in names], *[f"{short.get(n, n)} n" for n in names],
                "G", "why not"]:
        t.add_column(col, justify="right", no_wrap=True)
    order = sorted(range(len(rows)), key=lambda i: -rows[i]["G"] if rows[i]["admissible"] else 1e9)
    for i in order:
        r = rows[i]
        t.add_row("▶" if r["chosen"] else "", f"{r['v']:.2f}", f"{r['w_deg']:.0f}",
                  *[f"{r['raw'][n]:.3f}" for n in names], *[f"{r['normalised'][n]:.4f}" for n in names],
                  f"{r['G']:.5f}" if r["admissible"] else "-", REASON_SHORT.get(r["reason"], r["reason"]))
    console = Console()
    if rec_ev is not None:
        console.print(recovery_note(rec_ev, doc["recorded_choice"]["v"], doc["recorded_choice"]["w"]))
    Console(width=max(console.width, 130)).print(t)  # the table is wide; never squeeze the numbers
    return 0

