"""The config models: pydantic, ``extra="forbid"``, one per table of a scenario file.

Reading files, merging them and ``--set`` overrides are in ``loading.py``; ``configs/default.toml``
documents every key with its unit. ``config_hash`` identifies a resolved config in every result.
"""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any, Literal

from pydantic import BaseModel, Field, field_validator, model_validator

from .bundled import unknown_planner, unknown_robot
from .config_base import (
    FAR,
    FAST,
    LONG,
    MAX_MAP_CELLS,
    MAX_ROLLOUT_WORK,
    MAX_RUN_STEPS,
    _coordinates,
    _known,
    _Model,
)
from .config_local import LocalPlannerConfig


class MapConfig(_Model):
    file: str | None = Field(None, description="the map file; relative paths: the scenario's folder first, then the "
                                               "bundled maps/")
    format: Literal["auto", "text", "image", "ros", "movingai"] = Field(
        "auto", description="the map's format (auto: by file extension)")
    resolution: float | None = Field(None, ge=1e-6, le=1e6,
                                     description="m per cell, for text/image/movingai maps; unset: an image's sidecar "
                                                 "YAML (NAME.yaml beside NAME.png, a ROS map_server YAML), else 1 m "
                                                 "(a ROS map's own YAML always sets it)")
    origin: tuple[float, float] = Field((0.0, 0.0), description="m, world position of the map's lower-left corner "
                                                                "(text/image/movingai)")
    inflation_radius: float = Field(0.0, ge=0, le=100.0,
                                    description="m; A* pays a cost in cells whose centre is closer than this to an "
                                                "obstacle (beyond the robot's inscribed radius; 0 = off); planning only")
    cost_scaling_factor: float = Field(3.0, gt=0, le=100.0,
                                       description="1/m; the cost decays as exp(-factor * (distance - inscribed radius))")
    unknown_as_blocked: bool = Field(True, description="ROS maps: cells between free_thresh and occupied_thresh "
                                                       "count as blocked")
    image_threshold: float = Field(0.5, gt=0, lt=1, description="image maps: grey level (0..1) below which a pixel "
                                                                "is blocked")
    @field_validator("origin")
    @classmethod
    def _origin(cls, v):
        _coordinates([v], "map.origin")
        return v

    max_cells: int = Field(50_000_000, gt=0, le=MAX_MAP_CELLS, description="refuse maps with more cells than this (memory guard)")


class RobotConfig(_Model):
    model: str = Field("custom", description="a bundled robot (configs/robots/NAME.toml, `eadfa robots`) whose "
                                             "values are applied over this table, or custom")
    radius: float = Field(0.4, gt=0, le=100.0, description="m, a disc robot (the paper's robot is 0.8 m across)")
    footprint: list[tuple[float, float]] | None = Field(
        None, description="m; a polygon [[x, y], ...] in the robot frame (x forward, y left), Nav2's convention, "
                          "a simple polygon around (0, 0); replaces radius (empty or absent: a disc)")
    cover_circles: int = Field(0, ge=0, le=8, description="circles the rollouts check a polygon footprint with "
                                                          "(0: chosen from its shape)")
    safety_distance: float = Field(0.75, gt=0, le=100.0, description="m; d_safe of the paper (Table 6)")
    v_min: float = Field(0.0, ge=-100.0, le=100.0, description="m/s; the lowest linear speed (< 0: the robot can "
                                                               "reverse, down to -v_max)")
    v_max: float = Field(0.8, gt=0, le=100.0, description="m/s; the highest linear speed (paper Table 6)")
    w_max_deg: float = Field(40.0, gt=0, le=720, description="deg/s; the highest turn rate, either way")
    a_v: float = Field(0.2, gt=0, le=1000.0, description="m/s^2; linear acceleration limit")
    a_w_deg: float = Field(50.0, gt=0, le=100_000.0, description="deg/s^2; angular acceleration limit")

    @model_validator(mode="after")
    def _speeds(self):
        if self.v_min > self.v_max:
            raise ValueError(f"v_min {self.v_min} exceeds v_max {self.v_max}")
        if self.v_min < -self.v_max:
            raise ValueError(f"v_min {self.v_min} is below -v_max {-self.v_max}")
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
            _coordinates(v, "footprint", 100.0)
            problem = polygon_problem(v)
            if problem:
                raise ValueError(f"the footprint {problem}")
        return v


class SimConfig(_Model):
    seed: int = Field(0, ge=0, le=2**63 - 1, description="recorded in every result; drives the jitter")
    max_time: float = Field(600.0, gt=0, le=LONG, description="s, simulated time before the outcome 'timeout'")
    wall_time_limit: float = Field(0.0, ge=0, le=LONG, description="s, wall-clock time per run (0: no limit)")
    deadlock_time: float = Field(10.0, gt=0, le=LONG, description="s; deadlock: a net displacement below deadlock_dist over "
                                                         "this time")
    deadlock_dist: float = Field(0.1, gt=0, le=FAR, description="m; see deadlock_time")
    no_progress_time: float = Field(30.0, gt=0, le=LONG, description="s; no progress: no gain of no_progress_dist toward the "
                                                            "Target and no new point in this time")
    no_progress_dist: float = Field(0.5, gt=0, le=FAR, description="m; see no_progress_time")
    pause_radius: float = Field(1.5, ge=0, le=FAR, description="m; both clocks pause while a moving obstacle is this close")
    moving_threshold: float = Field(0.05, ge=0, le=100.0, description="m/s; a contact begun at this speed or more is "
                                                            "'robot moving'")
    stop_on_collision: bool = Field(False, description="end the run at the first contact")
    jitter: bool = Field(False, description="perturb the obstacles' starts (+-jitter_pos) and speeds "
                                            "(+-jitter_speed) by the seed")
    jitter_pos: float = Field(0.1, ge=0, le=FAR, description="m; each obstacle's start shifted in +-this per axis "
                                                      "(with jitter)")
    jitter_speed: float = Field(0.05, ge=0, lt=1, description="fraction; each obstacle's speed scaled by 1 +- this "
                                                              "(with jitter)")
    jitter_start_pos: float = Field(0.0, ge=0, le=FAR, description="m; the start's x and y each shifted in +-this (the "
                                                           "global path is planned from there; 0: off)")
    jitter_start_heading_deg: float = Field(0.0, ge=0, le=180, description="deg; the initial heading shifted in "
                                                                           "+-this (0: off)")
    sensing_noise: float = Field(0.0, ge=0, le=FAR, description="m; std of a Gaussian error on the moving obstacles' centres "
                                                        "as the local planner reads them, every step")
    motion_interval: float = Field(2.0, gt=0, le=60.0, description="s; the obstacles' true motion is perturbed "
                                                                  "(motion_stop, motion_speed) in intervals this long")
    motion_stop: float = Field(0.0, ge=0, le=1, description="probability that an obstacle stands still for an "
                                                            "interval, unknown to the predictor (0: off)")
    motion_speed: float = Field(0.0, ge=0, lt=1, description="fraction; an obstacle's speed over an interval is "
                                                             "scaled by 1 +- this, drawn per interval (0: off)")


class ObstacleConfig(_Model):
    name: str = Field("", description="a label for the obstacle (empty: 'obstacle N', N counted from 1)")
    kind: Literal["linear", "pingpong", "waypoints"] = Field(
        description="the motion: linear (start + velocity * t) | pingpong (back and forth between two points) | "
                    "waypoints (along a polyline)")
    size: float = Field(0.8, gt=0, le=FAR, description="m, side of the square (a disc: its diameter, 2 * radius)")
    start: tuple[float, float] | None = Field(None, description="m, the centre at t = 0 (linear)")
    velocity: tuple[float, float] | None = Field(None, description="m/s, the velocity [vx, vy] (linear)")
    stop_at: tuple[float, float] | None = Field(None, description="m, optional (linear): stays there once reached")
    stop_time: float | None = Field(None, ge=0, le=LONG, description="s, optional (linear): stops at this time")
    points: list[tuple[float, float]] | None = Field(None, description="m (pingpong: two points; waypoints: the "
                                                                       "polyline)")
    speed: float = Field(0.0, ge=0, le=FAST, description="m/s, the speed along the points (pingpong, waypoints)")
    loop: bool = Field(True, description="waypoints: back to the first point, else stop at the last")
    start_time: float = Field(0.0, ge=0, le=LONG, description="s; waits at its first point until then")
    group: str | None = Field(None, description="obstacles of one group share their jitter draws")
    shape: Literal["square", "disc"] = Field("square", description="square (axis-aligned, side size) | disc (a "
                                                                   "round, pedestrian-like obstacle of radius radius)")
    radius: float | None = Field(None, gt=0, le=FAR, description="m, the disc's radius (shape disc; its size is 2 * radius)")

    @field_validator("start", "stop_at", "points")
    @classmethod
    def _where(cls, v, info):
        if v is not None:
            _coordinates(v if info.field_name == "points" else [v], info.field_name)
        return v

    @field_validator("velocity")
    @classmethod
    def _velocity(cls, v):
        if v is not None and not all(math.isfinite(c) and abs(c) <= FAST for c in v):
            raise ValueError(f"velocity components must be finite numbers within +-{FAST:g} m/s, got {list(v)}")
        return v

    @model_validator(mode="after")
    def _motion(self):
        if self.shape == "disc":
            if self.radius is None:
                raise ValueError("a disc obstacle needs a radius")
            if "size" in self.model_fields_set and self.size != 2.0 * self.radius:
                raise ValueError(f"a disc's size is its diameter, 2 * radius = {2.0 * self.radius:g}: give radius alone")
            self.size = 2.0 * self.radius
        elif self.radius is not None:
            raise ValueError("radius is for shape = \"disc\" (a square has size)")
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
    plugin: str = Field(description="the optimizer plugin this instance runs (`eadfa plugins --kind optimizer`)")
    params: dict[str, Any] = Field(default_factory=dict, description="that plugin's parameters")


class GlobalPlannerConfig(_Model):
    optimizers: list[str] = Field(default_factory=lambda: ["once", "twice", "thrice"],
                                  description="the optimiser chain, by instance name or plugin name; [] or "
                                              "[\"none\"] = A* only")
    instances: dict[str, OptimizerInstance] = Field(default_factory=dict,
                                                    description="optimiser instances by name: the plugin each runs "
                                                                "and its parameters")
    threshold: Literal["astar", "d_safe"] = Field(
        "astar", description="clearance kept by the optimisers: astar = min(d_safe, the A* path's own minimum "
                             "clearance) | d_safe = d_safe itself (stricter: often deletes only collinear points)")
    cost_weight: float = Field(2.0, ge=0, le=1000.0,
                               description="a move costs its length * (1 + cost_weight * the cell's inflation cost)")


class SceneConfig(_Model):
    kind: Literal["clutter", "pairs", "blocks"] = Field(description="the generator (docs/scenes.md, "
                                                                    "docs/dynamic-scenes.md): clutter, pairs, blocks")
    seed: int = Field(0, ge=0, le=2**31, description="the scene of a run with seed s is generated from seed + s")
    params: dict[str, Any] = Field(default_factory=dict, description="the generator's parameters (docs/scenes.md)")


# --- recovery behaviours (docs/recovery-and-predictors.md) ---
class RecoveryConfig(_Model):
    behaviours: list[str] = Field(default_factory=list,
                                  description="recovery plugins tried in this order once the robot is stuck or "
                                              "oscillates (`eadfa plugins --kind recovery`); [] = off")
    params: dict[str, dict[str, Any]] = Field(default_factory=dict,
                                              description="behaviour -> its parameters (`eadfa plugins --kind "
                                                          "recovery`)")
    stuck_time: float = Field(5.0, gt=0, le=600, description="s; stuck: moved less than stuck_dist in this long "
                                                             "while not reached (also what a 'stuck' event reports)")
    stuck_dist: float = Field(0.1, gt=0, description="m; see stuck_time")
    progress_time: float = Field(8.0, gt=0, le=600, description="s; no progress: the distance to the local goal did "
                                                               "not shrink by progress_dist in this long (a robot "
                                                               "circling on the spot; time with a moving obstacle "
                                                               "within v_max * predict_time does not count)")
    progress_dist: float = Field(0.3, gt=0, description="m; see progress_time")
    approach_time: float = Field(3.0, gt=0, le=30, description="s; approach: a robot standing for 1 s sees a moving "
                                                               "square that, going on at its velocity, comes within "
                                                               "approach_dist in this long (behaviours that answer it: "
                                                               "retreat)")
    approach_dist: float = Field(0.5, gt=0, description="m; see approach_time")
    oscillation_flips: int = Field(6, ge=2, description="oscillating: the turn rate changed sign this often within "
                                                        "oscillation_time ...")
    oscillation_time: float = Field(6.0, gt=0, description="s; ... while the robot moved less than oscillation_dist")
    oscillation_dist: float = Field(0.3, gt=0, description="m; see oscillation_time")
    margin: float = Field(0.05, ge=0, description="m; a behaviour's motion must keep this gap to walls and moving "
                                                  "obstacles, checked over check_time")
    check_time: float = Field(1.0, gt=0, le=10, description="s; each recovery command is rolled out this long (then "
                                                            "held) against walls and predicted squares before it is "
                                                            "sent")
    cooldown: float = Field(3.0, ge=0, description="s; after a recovery ends, detection waits this long")


class PluginsConfig(_Model):
    modules: list[str] = Field(default_factory=list, description="extra modules to import for plugins")


class Scenario(_Model):
    name: str = Field("custom", description="scenario name, recorded in every result")
    description: str = Field("", description="free text about the scenario")
    planner: str = Field("ea-dfa", description="a planner preset, configs/planners/NAME.toml: ea-dfa (the paper's "
                                               "method) | ea-dfa+ (ours) | dwa (traditional DWA)")
    map: MapConfig = Field(default_factory=MapConfig, description="the map and how it is read")
    start: tuple[float, float] | None = Field(None, description="m, the Start [x, y], world frame (x right, y up, "
                                                                "origin the map's lower-left corner)")
    goal: tuple[float, float] | None = Field(None, description="m, the Target [x, y], world frame")
    robot: RobotConfig = Field(default_factory=RobotConfig, description="the robot's shape and limits")
    global_planner: GlobalPlannerConfig = Field(default_factory=GlobalPlannerConfig,
                                                description="A* and the optimiser chain")
    local_planner: LocalPlannerConfig = Field(default_factory=LocalPlannerConfig,
                                              description="the DWA local planner")
    sim: SimConfig = Field(default_factory=SimConfig, description="the simulation: time limits, failure clocks, "
                                                                  "seeded perturbations")
    obstacles: list[ObstacleConfig] = Field(default_factory=list, description="the moving obstacles, a list of "
                                                                              "[[obstacles]] tables")
    scene: SceneConfig | None = Field(None, description="a generated scene: the map, start, goal (and obstacles) "
                                                        "come from a seeded generator")
    recovery: RecoveryConfig = Field(default_factory=RecoveryConfig, description="recovery behaviours for a stuck "
                                                                                  "robot (off by default)")
    plugins: PluginsConfig = Field(default_factory=PluginsConfig, description="where plugins come from")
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
        steps = self.sim.max_time / lp.dt
        if steps > MAX_RUN_STEPS:
            raise ValueError(f"sim.max_time {self.sim.max_time:g} s is {steps:.3g} control steps of local_planner.dt "
                             f"{lp.dt:g} s, more than the limit of {MAX_RUN_STEPS}: lower sim.max_time")
        work = lp.v_samples * lp.w_samples * (lp.predict_time / lp.dt)
        if work > MAX_ROLLOUT_WORK:
            raise ValueError(f"local_planner: up to {lp.v_samples} x {lp.w_samples} candidates x "
                             f"{lp.predict_time / lp.dt:.3g} rollout steps (predict_time / dt) = {work:.3g} per control "
                             f"step, more than the limit of {MAX_ROLLOUT_WORK:g}: lower v_samples, w_samples or "
                             "predict_time, or raise dt")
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
        if v is not None:
            _coordinates([v], "start/goal")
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
