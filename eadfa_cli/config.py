"""The config models: pydantic, ``extra="forbid"``, one per table of a scenario file.

Reading files, merging them and ``--set`` overrides are in ``loading.py``; ``configs/default.toml``
documents every key with its unit. ``config_hash`` identifies a resolved config in every result.
"""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .bundled import unknown_planner, unknown_robot


def _known(name: str, complaint) -> str:
    """``name`` if ``complaint(name)`` finds nothing wrong with it, else that complaint as the error."""
    problem = complaint(name)
    if problem:
        raise ValueError(problem)
    return name


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_default=True, allow_inf_nan=False)


class MapConfig(_Model):
    file: str | None = Field(None, description="map file; relative paths: the scenario's folder, then bundled maps/")
    format: Literal["auto", "text", "image", "ros", "movingai"] = "auto"
    resolution: float | None = Field(None, ge=1e-6, le=1e6,
                                     description="m per cell for text/image/movingai maps; unset: an image's sidecar "
                                                 "YAML (NAME.yaml beside NAME.png), else 1 (ROS: from its YAML)")
    origin: tuple[float, float] = Field((0.0, 0.0), description="world position of the lower-left corner, m")
    inflation_radius: float = Field(0.0, ge=0, le=100.0,
                                    description="m; A* pays a cost in cells whose centre is closer than this to an "
                                                "obstacle (beyond the robot's inscribed radius; 0 = off); planning only")
    cost_scaling_factor: float = Field(3.0, gt=0, le=100.0,
                                       description="1/m; the cost decays as exp(-factor * (distance - inscribed radius))")
    unknown_as_blocked: bool = True
    image_threshold: float = Field(0.5, gt=0, lt=1)
    max_cells: int = Field(50_000_000, gt=0)


class RobotConfig(_Model):
    model: str = Field("custom", description="a bundled robot (configs/robots/NAME.toml, `eadfa robots`) whose "
                                             "values are applied over this table, or custom")
    radius: float = Field(0.4, gt=0, le=100.0, description="m, a disc robot (the paper's robot is 0.8 m across)")
    footprint: list[tuple[float, float]] | None = Field(
        None, description="polygon [[x, y], ...] in the robot frame (x forward, y left, m); replaces radius "
                          "(empty or absent: a disc)")
    cover_circles: int = Field(0, ge=0, le=8, description="circles the rollouts check a polygon footprint with "
                                                          "(0: chosen from its shape)")
    safety_distance: float = Field(0.75, gt=0, description="d_safe, m")
    v_min: float = Field(0.0, ge=0, description="m/s")
    v_max: float = Field(0.8, gt=0, description="m/s")
    w_max_deg: float = Field(40.0, gt=0, le=720, description="deg/s")
    a_v: float = Field(0.2, gt=0, description="linear acceleration limit, m/s^2")
    a_w_deg: float = Field(50.0, gt=0, description="angular acceleration limit, deg/s^2")

    @model_validator(mode="after")
    def _speeds(self):
        if self.v_min > self.v_max:
            raise ValueError(f"v_min {self.v_min} exceeds v_max {self.v_max}")
        return self

    @field_validator("model")
    @classmethod
    def _model(cls, v):
        return _known(v, unknown_robot)

    @field_validator("footprint")
    @classmethod
    def _polygon(cls, v):
        from .footprint import polygon_problem

        if v:
            problem = polygon_problem(v)
            if problem:
                raise ValueError(f"the footprint {problem}")
        return v


class LocalPlannerConfig(_Model):
    dt: float = Field(0.1, gt=0, le=1.0, description="control cycle, s")
    predict_time: float = Field(3.0, gt=0, le=30.0, description="rollout horizon, s")
    v_res: float = Field(0.01, gt=0, description="m/s")
    w_res_deg: float = Field(1.0, gt=0, description="deg/s")
    v_samples: int = Field(21, ge=2, le=1001, description="at most this many speeds per window (coarser than v_res "
                                                          "when the window is wide)")
    w_samples: int = Field(41, ge=3, le=2001, description="at most this many turn rates per window")
    max_rollout_turn_deg: float = Field(180.0, ge=0, le=3600,
                                        description="deg; a rollout stops once it has turned this much "
                                                    "(0: followed for predict_time whatever its turn)")
    weights: dict[str, float] = Field(default_factory=lambda: {"heading": 0.05, "safety": 0.1, "velocity": 0.2})
    safety_form: Literal["endpoint", "guarded", "trajectory"] = "guarded"
    saturation: bool = True
    k_sat: float = Field(2.0, gt=0, description="d_sat = k_sat * d_safe")
    saturation_reference: Literal["cell-centre", "gap"] = "cell-centre"
    dynamic_obstacles: Literal["ignore", "current", "predictive"] = "current"
    predictive_footprints: Literal["both", "velocity"] = "both"
    guidance: Literal["path", "target"] = "path"
    initial_heading: Literal["path", "fixed", "target"] = "path"
    initial_heading_deg: float = 0.0
    weighting: str = "adaptive-2"
    weighting_params: dict[str, Any] = Field(default_factory=dict)
    rho_mode: Literal["trajectory-end", "per-candidate"] = "trajectory-end"
    replan: bool = False
    max_replans: int = Field(3, ge=0)
    goal_visibility: bool = False
    replan_around_obstacles: bool = False
    visibility_replan_after: float = Field(2.0, gt=0, description="s")
    goal_tolerance: float = Field(0.2, gt=0, description="m")
    switch_radius: float = Field(1.0, gt=0, description="cells")
    goal_speed_cap: bool = True
    turn_in_place_deg: float | None = Field(None, gt=0, le=180,
                                            description="deg; slow to turn_speed while the local goal is this far off the heading")
    turn_speed: float = Field(0.1, ge=0, description="m/s")
    clearance_cap: float = Field(5.0, gt=0, description="m; obstacles farther than this are not seen")

    @field_validator("weights")
    @classmethod
    def _weights(cls, v):
        for k, w in v.items():
            if not math.isfinite(w) or w < 0:
                raise ValueError(f"weight {k!r} must be a finite number >= 0, got {w}")
        return v

    @model_validator(mode="after")
    def _horizon(self):
        if self.dt >= self.predict_time:
            raise ValueError(f"dt {self.dt} s must be smaller than predict_time {self.predict_time} s")
        return self


class SimConfig(_Model):
    seed: int = Field(0, ge=0)
    max_time: float = Field(600.0, gt=0, description="simulated s before 'timeout'")
    wall_time_limit: float = Field(0.0, ge=0, description="wall-clock s per run, 0 = none")
    deadlock_time: float = Field(10.0, gt=0, description="s")
    deadlock_dist: float = Field(0.1, gt=0, description="m")
    no_progress_time: float = Field(30.0, gt=0, description="s")
    no_progress_dist: float = Field(0.5, gt=0, description="m")
    pause_radius: float = Field(1.5, ge=0, description="m: deadlock clocks pause while an obstacle is this close")
    moving_threshold: float = Field(0.05, ge=0, description="m/s: robot 'moving' at a contact")
    stop_on_collision: bool = False
    jitter: bool = False
    jitter_pos: float = Field(0.1, ge=0, description="m")
    jitter_speed: float = Field(0.05, ge=0, lt=1, description="fraction")
    jitter_start_pos: float = Field(0.0, ge=0, description="m, start x and y each in +-this (0: off)")
    jitter_start_heading_deg: float = Field(0.0, ge=0, le=180, description="degrees, initial heading in +-this")
    sensing_noise: float = Field(0.0, ge=0, description="m, std of the obstacle centres the local planner reads")


class ObstacleConfig(_Model):
    name: str = ""
    kind: Literal["linear", "pingpong", "waypoints"]
    size: float = Field(0.8, gt=0, description="side of the square, m")
    start: tuple[float, float] | None = None
    velocity: tuple[float, float] | None = None
    stop_at: tuple[float, float] | None = None
    stop_time: float | None = Field(None, ge=0)
    points: list[tuple[float, float]] | None = None
    speed: float = Field(0.0, ge=0, description="m/s (pingpong, waypoints)")
    loop: bool = True
    start_time: float = Field(0.0, ge=0, description="s: waits at its first point until then")
    group: str | None = Field(None, description="obstacles of one group share their jitter draws")

    @model_validator(mode="after")
    def _motion(self):
        if self.kind == "linear":
            if self.start is None or self.velocity is None:
                raise ValueError("a linear obstacle needs start and velocity")
        else:
            if not self.points or len(self.points) < 2:
                raise ValueError(f"a {self.kind} obstacle needs at least two points")
            if self.kind == "pingpong" and len(self.points) != 2:
                raise ValueError("a pingpong obstacle needs exactly two points")
            if self.speed <= 0:
                raise ValueError(f"a {self.kind} obstacle needs a speed > 0")
        return self


class OptimizerInstance(_Model):
    plugin: str
    params: dict[str, Any] = Field(default_factory=dict)


class GlobalPlannerConfig(_Model):
    optimizers: list[str] = Field(default_factory=lambda: ["once", "twice", "thrice"])
    instances: dict[str, OptimizerInstance] = Field(default_factory=dict)
    threshold: Literal["astar", "d_safe"] = "astar"
    cost_weight: float = Field(2.0, ge=0, le=1000.0,
                               description="a move costs its length * (1 + cost_weight * the cell's inflation cost)")


class SceneConfig(_Model):
    kind: Literal["clutter", "pairs"] = Field(description="the generator (docs/scenes.md): clutter, pairs")
    seed: int = Field(0, ge=0, le=2**31, description="the scene of a run with seed s is generated from seed + s")
    params: dict[str, Any] = Field(default_factory=dict, description="the generator's parameters (docs/scenes.md)")


class PluginsConfig(_Model):
    modules: list[str] = Field(default_factory=list, description="extra modules to import for plugins")


class Scenario(_Model):
    name: str = "custom"
    description: str = ""
    planner: str = Field("ea-dfa", description="a planner preset: configs/planners/NAME.toml")
    map: MapConfig = Field(default_factory=MapConfig)
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    robot: RobotConfig = Field(default_factory=RobotConfig)
    global_planner: GlobalPlannerConfig = Field(default_factory=GlobalPlannerConfig)
    local_planner: LocalPlannerConfig = Field(default_factory=LocalPlannerConfig)
    sim: SimConfig = Field(default_factory=SimConfig)
    obstacles: list[ObstacleConfig] = Field(default_factory=list)
    scene: SceneConfig | None = Field(None, description="a generated scene: the map, start, goal (and obstacles) "
                                                        "come from a seeded generator")
    plugins: PluginsConfig = Field(default_factory=PluginsConfig)
    metrics: dict[str, dict[str, Any]] = Field(default_factory=dict,
                                               description="metric plugin -> its parameters (docs/metrics.md)")

    @model_validator(mode="after")
    def _window(self):
        lp, rb = self.local_planner, self.robot
        if lp.v_res > 2 * rb.a_v * lp.dt + 1e-12 and lp.v_res > rb.v_max:
            raise ValueError(f"local_planner.v_res {lp.v_res} m/s is larger than the speed window")
        if lp.w_res_deg > 2 * rb.a_w_deg * lp.dt + 1e-12:
            raise ValueError(f"local_planner.w_res_deg {lp.w_res_deg} is larger than the turn window "
                             f"2*a_w_deg*dt = {2 * rb.a_w_deg * lp.dt:g} deg/s")
        return self

    @field_validator("planner")
    @classmethod
    def _planner(cls, v):
        return _known(v, unknown_planner)

    @field_validator("start", "goal")
    @classmethod
    def _finite(cls, v):
        if v is not None and not all(math.isfinite(c) for c in v):
            raise ValueError("coordinates must be finite numbers")
        return v


def config_hash(scenario: BaseModel) -> str:
    """sha256 of the resolved config as canonical JSON, first 16 hex digits. ``sim.seed`` is left
    out: every result records its seed beside the hash, so the runs of one sweep cell share their
    hash, and ``eadfa simulate --seed N`` gives the hash of the sweep run with seed N."""
    doc = scenario.model_dump(mode="json")
    if isinstance(doc.get("sim"), dict):
        doc["sim"].pop("seed", None)
    blob = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]
