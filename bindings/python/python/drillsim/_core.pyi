"""Typed stubs of the extension module drillsim._core."""

from typing import Any, Optional, TypedDict

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

class ParamsError(ValueError):
    """A params file or override that is refused (key, value, what is allowed)."""

class InputError(ValueError):
    """An input refused as the node refuses it on its topic; nothing of the call is latched."""

class SimulationError(RuntimeError):
    """A run that cannot go on: a non-finite state or a failed step."""

class Samples(TypedDict):
    """Samples by column, one row per sample (the CSV contract's columns)."""

    time: Array  # (n,) s
    x: Array  # (n, bodies) m
    y: Array  # (n, bodies) m
    z: Array  # (n, bodies) m, from the initial position
    phi: Array  # (n, bodies) rad
    omega: Array  # (n, bodies) rad/s
    axial_force: Array  # (n, hinges) N, compression positive
    torque: Array  # (n, hinges) N m
    wob: Array  # (n,) N
    tob: Array  # (n,) N m
    rop: Array  # (n,) m/s
    surface_torque: Array  # (n,) N m
    hook_load: Array  # (n,) N
    stabilizer_fx: Array  # (n, stabilizers) N
    stabilizer_fy: Array  # (n, stabilizers) N
    # Wall contact per body (well.wall_contact; otherwise (n, 0)):
    wall_normal: Array  # (n, bodies) N, normal force of the wall, >= 0
    wall_axial_friction: Array  # (n, bodies) N, along the axis, up positive
    wall_tangential_friction: Array  # (n, bodies) N, round the axis (Z x n)
    wall_friction_torque: Array  # (n, bodies) N m, about the body's axis

class Mode(TypedDict):
    frequency_hz: float
    omega: float
    direction: str  # "axial", "torsional" or "lateral"
    damping_ratio: Optional[float]
    rigid: bool
    shape: Array  # (bodies, 6): x, y, z, rx, ry, rz

class Simulator:
    """A simulator of one params file: the string, its rig and its inputs."""

    def __init__(self, params: str, overrides: list[str] = ..., streams: bool = False) -> None:
        """Loads `params` with `overrides` ("key=value"); raises ParamsError when refused.
        With `streams`, also gathers the node's rig streams (see `streams`)."""
    @property
    def time(self) -> float:
        """Sim time (s)."""
    @property
    def steps(self) -> int:
        """Steps since the start or the last reset."""
    @property
    def time_step(self) -> float:
        """The fixed step h (s)."""
    @property
    def body_depths(self) -> Array:
        """Depth of each body's centre below the top (m)."""
    @property
    def stabilizer_depths(self) -> Array:
        """Depth of each stabilizer below the top (m)."""
    def set_inputs(
        self,
        *,
        surface_torque: Optional[float] = None,
        hook_load: Optional[float] = None,
        speed_setpoint: Optional[float] = None,
        controller: Optional[str] = None,
        acceleration: Optional[float] = None,
        vard_enabled: Optional[bool] = None,
        vard_amplitude: float = 0.0,
        vard_frequency: float = 0.0,
        drawworks_mode: Optional[str] = None,
        block_velocity: Optional[float] = None,
        wob_setpoint: Optional[float] = None,
        rop_limit: Optional[float] = None,
    ) -> None:
        """Latches inputs for the next step, checked as the node checks its topics
        (drawworks_*: the drawworks_command topic; what is left out keeps its value)."""
    def inject_incident(
        self,
        kind: str,
        value: float = 1.0,
        depth: float = 0.0,
        direction: float = 0.0,
        sensor: str = "torque",
        failure: str = "frozen",
    ) -> None:
        """Injects an incident from the next step, checked as the inject_incident service checks it."""
    def streams(self) -> dict[str, dict[str, Any]]:
        """The rig streams since the last call, {topic: {column: values}} (numbers as
        arrays, flags and text as lists, `time` in s); empties them. Needs streams=True."""
    def step(self, steps: int = 1) -> None:
        """Takes `steps` steps."""
    def run(self, duration: float, every: int = 1) -> Samples:
        """Runs `duration` s; returns the samples of every `every`-th step."""
    def sample(self) -> Samples:
        """The current sample (one row)."""
    def reset(self) -> None:
        """Back to the initial state and inputs."""

class Sweep:
    """A parameter sweep as `drillstring_sim sweep` sets it up and writes it."""

    def __init__(
        self, params: str, grid: list[str], duration: float, metrics: list[str] = ..., overrides: list[str] = ...
    ) -> None:
        """The sweep over `grid` ("KEY=START:STOP:COUNT" each); raises ParamsError as the CLI refuses."""
    def points(self) -> list[list[float]]:
        """Every point of the grid, the first axis varying slowest."""
    def header(self) -> str:
        """The CSV header."""
    def row(self, index: int) -> str:
        """Runs point `index` and returns its CSV row (a failed point says so, with the reason)."""
    def write_sorted(self, output: str) -> None:
        """Rewrites `output` in point order, as the CLI does at a sweep's end."""
    def write_parquet(self, csv: str, path: str) -> None:
        """Writes the CSV table `csv` as Parquet to `path`, as the CLI does for FILE.parquet."""
    def done(self, output: str) -> dict[int, str]:
        """The rows already in `output` that are points of this grid, by index."""

def modes(params: str, overrides: list[str] = ..., count: Optional[int] = None) -> list[Mode]:
    """The natural modes of the non-spinning string, lowest first."""
