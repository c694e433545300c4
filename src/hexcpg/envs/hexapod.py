"""``hexcpg/Hexapod-v0``: the CPG-driven robot as a Gymnasium environment.

    import gymnasium, hexcpg.envs
    env = gymnasium.make("hexcpg/Hexapod-v0", task="goal", body="hexapod", action="commands")

One environment step is one control period (``control_period``, 0.05 s:
20 Hz) of `hexcpg.Simulation`, the closed loop of ``hexcpg walk``.

Actions (``action=``):
  commands (default): Box(-1, 1, (2,)): [turn, speed]; turn is the leg
      neurons' turn command (-1 right .. 1 left), speed sets the stepping
      frequency freq = f_gait x (1 + 0.4 speed) (f_gait: the gait's preset).
  joints: Box of the actuators' ranges: hip angles [rad] then foot slides
      [m], held for the step; the circuit does not run.

Observations: Box of `observation_names(env)`, float32, in this order:
  height [m] body centre above the ground below it; roll, pitch [rad];
  cos_heading, sin_heading; v_forward, v_side [m/s] body-frame velocity;
  yaw_rate [rad/s]; cos_phase, sin_phase of the oscillator (0, 0 for
  joint actions); turn, freq [Hz] commands in force; contact per leg (0/1);
  hip angle per leg [rad]; foot slide per leg [m]; then the task's:
  goal: goal_forward, goal_left [m] the goal in the body frame, goal_distance [m];
  heading: heading_error [rad] (target - heading, in (-pi, pi]),
      speed_error [m/s] (target - forward speed), target_speed [m/s];
  terrain: progress [m] (x), to_go [m] (to the field's far end), off_axis [m] (y).

Tasks, rewards and ends (``task=``):
  goal: a point 1-2 m away, bearing within +-120 deg of the start heading
      (drawn from the reset seed).  Reward: the decrease of the distance to
      it [m] x 10 per step; +10 on reaching it (within 0.15 m:
      terminated, info["success"]).
  heading: a heading within +-90 deg and a speed 0.1-0.3 m/s to hold.
      Reward per step: (cos(heading error) - 2 s/m x |speed error|) x
      control_period [s]; no end but a fall or the step limit.
  terrain: a field of gaps, blocks, mixed or rough (``terrain=``, its seed
      from the reset seed) to cross within a 0.6 m corridor.  Reward: the
      forward progress [m] x 10 per step; +10 on reaching the field's far
      end (terminated, success); leaving the corridor ends it (terminated).
  Every task: a fall (tilted past 60 deg, or the body resting on something
  for 0.5 s) ends it with -10; ``max_episode_steps`` (default 600: 30 s)
  truncates it.
"""
from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..analysis.motion import FALL_REST_S, FALL_TILT_DEG
from ..app.stepping import Simulation
from ..app.video.render import RenderSettings, follow_camera, make_renderer
from ..core.errors import HexcpgError
from ..sim.presets import GAITS
from ..core.native import READ_HEAD
from ..sim.record import CONTACT_FORCE
from ..core.lazy import lazy_import

mujoco = lazy_import("mujoco")

TASKS = ("goal", "heading", "terrain")
ACTIONS = ("commands", "joints")
FIELDS = ("gaps", "blocks", "mixed", "rough")
GOAL_RADIUS = 0.15         # m: a goal this close is reached
CORRIDOR = 0.6             # m: the terrain task's corridor (|y| <= 0.3 m)
FREQ_RANGE = 0.4           # speed action: freq = f_gait x (1 + 0.4 a)
#: The observation's body and circuit block (height .. freq), before the per-leg ones.
HEAD_OBS = ("height", "roll", "pitch", "cos_heading", "sin_heading", "v_forward", "v_side", "yaw_rate",
            "cos_phase", "sin_phase", "turn", "freq")
HEAD = len(HEAD_OBS)
TASK_OBS = {"goal": ("goal_forward", "goal_left", "goal_distance"),
            "heading": ("heading_error", "speed_error", "target_speed"),
            "terrain": ("progress", "to_go", "off_axis")}


def _choice(name: str, value, allowed) -> str:
    if value not in allowed:
        raise HexcpgError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
    return value


class HexapodEnv(gym.Env):
    """See the module's docstring.  ``gait``, ``controller`` and further
    walk ``options`` (those of ``hexcpg walk``) choose the walk."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, task: str = "goal", body: str = "hexapod", action: str = "commands", *,
                 gait: str = "tripod", controller: str = "cpg", terrain: str = "mixed", control_period: float = 0.05,
                 render_mode: str | None = None, width: int = 480, height: int = 360, options: dict | None = None):
        self.task = _choice("task", task, TASKS)
        self.action_kind = _choice("action", action, ACTIONS)
        self.gait = _choice("gait", gait, tuple(GAITS))
        if render_mode not in (None, "rgb_array"):
            raise HexcpgError(f"render_mode must be rgb_array or None, got {render_mode!r}")
        self.render_mode = render_mode
        self.field = _choice("terrain", terrain, FIELDS) if task == "terrain" else None
        if action == "commands" and controller != "cpg":
            raise HexcpgError(f"action commands needs controller cpg (the commands change its circuit as a "
                              f"schedule does), got controller {controller!r}; use action joints")
        self.walk_options = {"body": body, "gait": gait, "controller": controller, "duration": 30.0,
                             "video": False, **(options or {})}
        if self.field:
            self.walk_options["terrain"] = self.field
        self.control_period = control_period
        self.sim = Simulation(self.walk_options, control_period=control_period)  # checks the options at once
        self.base_freq = GAITS[gait].freq
        self.sim.reset()
        model = self.sim.model
        n = self.n_legs = len(self.sim.state.legs)
        if self.action_kind == "commands":
            self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        else:
            lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
            self.action_space = spaces.Box(lo.astype(np.float32), hi.astype(np.float32), dtype=np.float32)
        self.names = (HEAD_OBS + tuple(f"contact_{l}" for l in self.sim.state.legs)
                      + tuple(f"hip_{l}" for l in self.sim.state.legs)
                      + tuple(f"foot_{l}" for l in self.sim.state.legs) + TASK_OBS[self.task])
        self.observation_space = spaces.Box(-np.inf, np.inf, (len(self.names),), dtype=np.float32)
        self._n = n
        self._buf = np.zeros(len(self.names), dtype=np.float32)   # the observation, filled in place
        self._renderer = None
        self._render_settings = RenderSettings(width, height)

    # -- episode --------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        walk_seed = int(rng.integers(1, 2**31 - 1))   # the start phase (0 would mean none)
        if self.field:
            terrain_seed = int(rng.integers(0, 2**31 - 1))
            self.sim = Simulation({**self.walk_options, "terrain_seed": terrain_seed},
                                  control_period=self.control_period)
        state = self.sim.reset(seed=walk_seed)
        self._layout, self._data = self.sim.layout, self.sim.data   # (a field task's change with each reset)
        self._height_at = self.sim.config.terrain.height_at
        self._turn, self._freq = 0.0, float(state.commands["freq"]) if state.commands else 0.0
        heading0 = state.heading
        if self.task == "goal":
            bearing = heading0 + rng.uniform(-2 * math.pi / 3, 2 * math.pi / 3)
            dist = rng.uniform(1.0, 2.0)
            self.goal = state.pos[:2] + dist * np.array([math.cos(bearing), math.sin(bearing)])
            self._last_distance = float(np.linalg.norm(self.goal - state.pos[:2]))
        elif self.task == "heading":
            self.target_heading = heading0 + rng.uniform(-math.pi / 2, math.pi / 2)
            self.target_speed = rng.uniform(0.1, 0.3)
        else:
            self.field_end = self.sim.config.terrain.field_end
            self._last_x = float(state.pos[0])
        self._resting = 0.0
        self._steps = 0
        now = self._read()
        return self._observe(now), self._info(now)

    def step(self, action):
        if self.action_kind == "commands":
            fast = type(action) is np.ndarray and action.shape == (2,) and action.dtype.kind == "f"
            turn, speed = (action if fast else np.asarray(action, dtype=float).reshape(2)).tolist()
            self._turn = min(1.0, max(-1.0, turn))
            self._freq = self.base_freq * (1.0 + FREQ_RANGE * min(1.0, max(-1.0, speed)))
            self.sim.advance({"turn": self._turn, "freq": self._freq})
        else:
            a = np.asarray(action, dtype=float).reshape(self.action_space.shape)
            self.sim.advance(joints=np.clip(a, self.action_space.low, self.action_space.high))
        self._steps += 1
        now = self._read()
        reward, terminated, success = self._reward(now)
        if self._fell(now):
            reward, terminated, success = reward - 10.0, True, False
        info = self._info(now)
        info["success"] = success
        return self._observe(now), float(reward), bool(terminated), False, info

    def _read(self) -> "_Now":
        """The walk now, read once from the physics' arrays (what a State holds; the environment reads it
        every step, so in one call, without making one: Simulation.read_body)."""
        r = self._reading = self.sim.read_body()
        return _Now(*r[:READ_HEAD].tolist())

    @property
    def goal(self) -> np.ndarray:
        """The goal task's point (x, y) [m]."""
        return self._goal

    @goal.setter
    def goal(self, xy) -> None:
        self._goal = np.array(xy, dtype=float).reshape(2)
        self._goal_xy = tuple(self._goal.tolist())   # read every step, as floats

    def _fell(self, now: "_Now") -> bool:
        tilt = math.degrees(max(abs(now.roll), abs(now.pitch)))
        self._resting = self._resting + self.control_period if now.body_touch > CONTACT_FORCE else 0.0
        return tilt > FALL_TILT_DEG or self._resting >= FALL_REST_S

    def _reward(self, now: "_Now") -> tuple[float, bool, bool]:
        x, y = now.x, now.y
        if self.task == "goal":
            gx, gy = self._goal_xy
            dist = math.hypot(gx - x, gy - y)
            reward = 10.0 * (self._last_distance - dist)
            self._last_distance = dist
            if dist < GOAL_RADIUS:
                return reward + 10.0, True, True
            return reward, False, False
        if self.task == "heading":
            err = math.remainder(self.target_heading - now.yaw, 2 * math.pi)
            return (math.cos(err) - 2.0 * abs(self.target_speed - now.v_forward)) * self.control_period, False, False
        reward = 10.0 * (x - self._last_x)
        self._last_x = x
        if x >= self.field_end:
            return reward + 10.0, True, True
        if abs(y) > 0.5 * CORRIDOR:
            return reward, True, False
        return reward, False, False

    def _observe(self, now: "_Now") -> np.ndarray:
        n, o, lay, r = self._n, self._buf, self._layout, self._reading
        x, y, c, si = now.x, now.y, now.c, now.s
        ground = 0.0 if lay.flat else float(self._height_at(np.array([x]), np.array([y]))[0])
        circuit = self.action_kind == "commands" and now.phase == now.phase   # (nan: no circuit)
        o[:HEAD] = (now.z - ground, now.roll, now.pitch, c, si, now.v_forward, -si * now.vx + c * now.vy, now.wz,
                    math.cos(now.phase) if circuit else 0.0, math.sin(now.phase) if circuit else 0.0,
                    self._turn, self._freq)
        if lay.leg_qpos is not None:   # the seed's robot: contacts, hips and feet as read
            o[HEAD:HEAD + 3 * n] = r[READ_HEAD:READ_HEAD + 3 * n]
        else:
            o[HEAD:HEAD + n] = r[READ_HEAD:READ_HEAD + n]
            o[HEAD + n:HEAD + 2 * n], o[HEAD + 2 * n:HEAD + 3 * n] = lay.leg_space(self._data.qpos)
        o[HEAD + 3 * n:] = self._task_obs(now)
        return o.copy()

    def _task_obs(self, now: "_Now") -> tuple[float, float, float]:
        x, y, c, si = now.x, now.y, now.c, now.s
        if self.task == "goal":
            gx, gy = self._goal_xy
            dx, dy = gx - x, gy - y
            return c * dx + si * dy, -si * dx + c * dy, math.hypot(dx, dy)
        if self.task == "heading":
            return (math.remainder(self.target_heading - now.yaw, 2 * math.pi), self.target_speed - now.v_forward,
                    self.target_speed)
        return x, self.field_end - x, y

    def _info(self, now: "_Now") -> dict:
        info = {"t": self.sim.time, "position": np.array((now.x, now.y, now.z)), "heading": now.yaw}
        if self.task == "goal":
            info["goal"] = self.goal.copy()
        return info

    # -- pictures -------------------------------------------------------
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = make_renderer(self.sim.model, self._render_settings)
        d = self.sim.data
        self._renderer.update_scene(d, camera=follow_camera(d.qpos[:3]))
        self._render_settings.apply_scene(self._renderer.scene)
        if self.task == "goal":
            _add_marker(self._renderer.scene, (*self.goal, 0.02))
        return self._renderer.render()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _add_marker(scene, pos, rgba=(0.9, 0.1, 0.1, 1.0)) -> None:
    """A red ball where the goal is."""
    if scene.ngeom >= scene.maxgeom:
        return
    mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_SPHERE, np.array([0.04, 0, 0]),
                        np.asarray(pos, dtype=float), np.eye(3).ravel(), np.asarray(rgba, dtype=np.float32))
    scene.ngeom += 1


class _Now:
    """The walk at one step, in floats (Simulation.read_body's first values): body centre x, y, z [m];
    roll, pitch, yaw [rad]; world velocity vx, vy, vz [m/s]; body-frame angular velocity wx, wy, wz
    [rad/s]; the oscillator's phase [rad] (nan: none); the body's touch force [N]; c, s the heading's
    cosine and sine; v_forward a State's speed, by its formula."""

    __slots__ = ("x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "wx", "wy", "wz", "phase", "body_touch",
                 "c", "s", "v_forward")

    def __init__(self, x, y, z, roll, pitch, yaw, vx, vy, vz, wx, wy, wz, phase, body_touch):
        self.x, self.y, self.z, self.roll, self.pitch, self.yaw = x, y, z, roll, pitch, yaw
        self.vx, self.vy, self.vz, self.wx, self.wy, self.wz = vx, vy, vz, wx, wy, wz
        self.phase, self.body_touch = phase, body_touch
        self.c, self.s = math.cos(yaw), math.sin(yaw)
        self.v_forward = self.c * vx + self.s * vy


def observation_names(env) -> tuple[str, ...]:
    """The observation vector's entries, in order (see the module's docstring for units)."""
    return env.unwrapped.names
