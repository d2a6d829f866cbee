"""List the bundled robot models (configs/robots/NAME.toml): footprint, speeds, accelerations.

Examples:

  # a table; --json: one JSON object on stdout
  eadfa robots

  # use one (plan, simulate, sweep and scenes generate take --robot)
  eadfa simulate --robot jackal

Exit codes: 0 done.
"""

from __future__ import annotations

from typing import Annotated

import typer

from ..io import finite_json
from ._common import Quiet, Verbose


def robot_override(name: str | None) -> list[str]:
    """The ``--set`` item a ``--robot NAME`` option stands for (none without the option)."""
    if name is None:
        return []
    from ..bundled import unknown_robot
    from ..errors import ConfigError

    problem = unknown_robot(name)
    if problem:
        raise ConfigError(problem, source="--robot")
    return [f'robot.model="{name}"']


def robots(
    as_json: Annotated[bool, typer.Option("--json", help="One JSON object on stdout.")] = False,
    quiet: Quiet = False,
    verbose: Verbose = False,
) -> int:
    """List the bundled robot models: footprint, speed and acceleration limits."""
    import math

    from ._common import info, set_verbosity

    set_verbosity(quiet, verbose)

    from ..bundled import bundled_robots
    from ..footprint import footprint_of
    from ..loading import load_scenario

    rows = []
    for name, path in bundled_robots().items():
        scn, _ = load_scenario(None, [f'robot.model="{name}"'])
        rb, fp = scn.robot, footprint_of(scn.robot)
        first = path.read_text(encoding="utf-8").splitlines()[0].lstrip("# ").strip()
        info(f"robot {name}: {path}")
        rows.append({"name": name, "file": path.name, "about": first, "footprint": fp.as_dict(),
                     "v_max": rb.v_max, "w_max": math.radians(rb.w_max_deg), "a_v": rb.a_v,
                     "a_w": math.radians(rb.a_w_deg), "safety_distance": rb.safety_distance,
                     "v_samples": scn.local_planner.v_samples, "w_samples": scn.local_planner.w_samples,
                     "predict_time": scn.local_planner.predict_time})
    if as_json:
        print(finite_json({"robots": rows}))
        return 0
    from rich.console import Console
    from rich.table import Table

    t = Table(title="robot models (use one with --robot NAME); m, s, rad")
    for col, just in (("name", "left"), ("footprint", "left"), ("v_max", "right"), ("w_max", "right"),
                      ("a_v", "right"), ("a_w", "right"), ("d_safe", "right")):
        t.add_column(col, justify=just, no_wrap=True)
    for r in rows:
        fp = r["footprint"]
        shape = (f"disc r {fp['inscribed_radius']:g}" if fp["kind"] == "disc" else
                 f"{len(fp['vertices'])}-gon r {fp['inscribed_radius']:.2f}–{fp['circumscribed_radius']:.2f}")
        t.add_row(r["name"], shape, f"{r['v_max']:g}", f"{r['w_max']:.2f}", f"{r['a_v']:g}", f"{r['a_w']:.1f}",
                  f"{r['safety_distance']:g}")
    Console().print(t)
    return 0
