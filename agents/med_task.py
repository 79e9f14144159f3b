"""The MedSwing-v0 training task: randomised swings, a normalised torque action and a landing reward.

:class:`MedTrainingEnv` wraps ``MedSwingEnv`` for a learning agent:

* the action is a ∈ [-1, 1], mapped affinely onto the torque limits, u = u_lo + (a + 1)/2 (u_hi − u_lo)
  (SB3's SAC squashes to [-1, 1]; a symmetric box keeps PPO's Gaussian centred);
* the observation is the environment's own (names in ``observation_names``), unscaled;
* every episode draws (from the wrapper's seeded generator) the start phase, whether the plant's
  CGB parameters are drawn within the Table I bounds (total mass fixed, Kreuk 2021), a torque or
  push pulse at swing start, and the target z_ref uniformly within ``z_ref_range`` intersected
  with that plant's reachable range from that start (:func:`reachable_range`; many Table I plants
  and late starts fall for every constant torque: such draws are redrawn, up to
  ``MAX_DRAWS`` times, else the nominal plant from toe-off is used); the environment adds its
  initial-state noise;
* the training reward replaces the thesis's quadratic landing cost by an absolute one,
  r_terminal = −|z_hs − z_ref| / ``miss_scale_m``, plus r_k = −``torque_cost`` (u_k / u_hi)² every
  step: the quadratic cost is flat near the target (a 1 cm miss costs 1 % of a 10 cm one), so a
  learner gets almost no signal where the success criterion (1 cm) lives. A fall is charged as a
  landing at z = 0 and a swing without heel strike at the z it reached, as the environment does.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from exo_env.med import cgb as K
from exo_env.med.env import DISTURBANCE_SEGMENTS, MedSwingEnv
from exo_env.med.params import cgb_array

MAX_DRAWS = 20

#: defaults of the ``task`` section of a training config
TASK_DEFAULTS: dict[str, Any] = {
    "z_ref_range": [0.45, 1.35],  # m, uniform; the reference sweep's 0.5-1.3 m with a margin
    "start_phase_probability": 0.5,  # chance that a swing starts later than toe-off
    "start_phase_range": [0.0, 0.4],  # fraction of the recorded swing, uniform, when it does
    "initial_state_noise": True,  # the environment's initial-state noise (0.01 rad, 0.05 rad/s)
    "params_probability": 0.5,  # chance that the plant's CGB parameters are drawn in Table I bounds
    "disturbance_probability": 0.25,  # chance of a 10 ms pulse at swing start
    "disturbance_segments": ["swing_leg", "stance_leg", "hip"],
    "disturbance_amplitude": 30.0,  # N·m (legs) or N (hip), uniform in ±this
    "miss_scale_m": 0.05,  # m; a miss of this size costs 1
    "torque_cost": 0.001,  # per step at full torque
}


def check_task(task: Mapping[str, Any], where: str = "task") -> dict[str, Any]:
    """The task section with defaults filled in; ``ValueError`` naming the key for a bad value."""
    unknown = sorted(set(task) - set(TASK_DEFAULTS))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; valid: {sorted(TASK_DEFAULTS)}")
    out = {**TASK_DEFAULTS, **task}

    def rng2(key: str, lo: float, hi: float) -> None:
        v = out[key]
        if not (isinstance(v, (list, tuple)) and len(v) == 2 and all(isinstance(a, (int, float)) for a in v)):
            raise ValueError(f"{where}.{key} must be [low, high], got {v!r}")
        if not (lo <= v[0] <= v[1] <= hi):
            raise ValueError(f"{where}.{key} must satisfy {lo} <= low <= high <= {hi}, got {v!r}")
        out[key] = [float(v[0]), float(v[1])]

    rng2("z_ref_range", 1e-3, 2.0)
    rng2("start_phase_range", 0.0, 0.95)
    for key in ("start_phase_probability", "params_probability", "disturbance_probability"):
        v = out[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 <= v <= 1.0:
            raise ValueError(f"{where}.{key} must be a probability in [0, 1], got {v!r}")
        out[key] = float(v)
    for key, lo in (("disturbance_amplitude", 0.0), ("miss_scale_m", 1e-6), ("torque_cost", 0.0)):
        v = out[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v >= lo):
            raise ValueError(f"{where}.{key} must be a finite number >= {lo}, got {v!r}")
        out[key] = float(v)
    if not isinstance(out["initial_state_noise"], bool):
        raise ValueError(f"{where}.initial_state_noise must be true or false, got {out['initial_state_noise']!r}")
    segs = out["disturbance_segments"]
    if not (isinstance(segs, (list, tuple)) and segs and all(s in DISTURBANCE_SEGMENTS for s in segs)):
        raise ValueError(f"{where}.disturbance_segments must be a non-empty list of {sorted(DISTURBANCE_SEGMENTS)}")
    out["disturbance_segments"] = list(segs)
    return out


def torque_of_action(a: float, u_lo: float, u_hi: float) -> float:
    """The torque (N·m) of a normalised action a ∈ [-1, 1] (clipped)."""
    a = min(1.0, max(-1.0, float(a)))
    return u_lo + 0.5 * (a + 1.0) * (u_hi - u_lo)


def reachable_range(x: np.ndarray, P: np.ndarray, u_lo: float, u_hi: float) -> tuple[float, float] | None:
    """(min, max) of the heel-strike distance z (m) of the CGB ``P`` from state ``x`` under the
    constant torques u_lo and u_hi (the plant's reach with constant torque, as Algorithm 2 of
    Kreuk 2021 searches it); None when either swing falls or does not land within 2 s."""
    z = []
    for u in (u_lo, u_hi):
        status, xe, _ = K.swing(x, P, u)
        if status != K.HEEL_STRIKE:
            return None
        z.append(P[4] * (math.sin(xe[0]) - math.sin(xe[1])))
    return min(z), max(z)


def landing_miss(info: Mapping[str, Any]) -> float:
    """z_hs − z_ref of a finished episode, m; a fall counts as a landing at z = 0, a swing without
    heel strike as a landing at the z it reached (the environment's own charging)."""
    reason = info["terminated_by"]
    if reason == "heel_strike":
        return float(info["z_hs"]) - float(info["z_ref"])
    if reason == "no_heel_strike":
        return float(info["z"]) - float(info["z_ref"])
    return -float(info["z_ref"])


class MedTrainingEnv(gym.Env):
    """MedSwing-v0 (CGB plant, torque actuator) with per-episode randomisation for training.

    ``env_kwargs`` go to ``MedSwingEnv`` (its ``randomize`` and ``disturbance`` are set here);
    ``task`` is the ``task`` section (:data:`TASK_DEFAULTS`). ``info`` is the environment's, plus
    ``miss`` (z_hs − z_ref, m) and ``success`` (|miss| ≤ 1 cm) at the end of an episode.
    """

    metadata: dict[str, Any] = {"render_modes": []}
    SUCCESS_M = 0.01

    def __init__(self, env_kwargs: Mapping[str, Any] | None = None, task: Mapping[str, Any] | None = None) -> None:
        super().__init__()
        kw = dict(env_kwargs or {})
        for key in ("randomize", "disturbance", "actuator", "plant"):
            if key in kw:
                raise ValueError(f"env.{key} is set by the training task, not the config")
        self.task = check_task(task or {})
        self._nominal = MedSwingEnv(**kw, randomize=self._randomize(False))
        self._varied = MedSwingEnv(**kw, randomize=self._randomize(True))
        self.env = self._nominal
        self.u_lo, self.u_hi = self._nominal.torque_limits
        self.observation_names = self._nominal.observation_names
        self.observation_space = self._nominal.observation_space
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._rng = np.random.default_rng()

    def _randomize(self, params: bool) -> dict[str, Any]:
        return {"initial_state": self.task["initial_state_noise"], "params": params}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        t, rng = self.task, self._rng
        disturbance = None
        if rng.random() < t["disturbance_probability"]:
            seg = t["disturbance_segments"][int(rng.integers(len(t["disturbance_segments"])))]
            amp = float(rng.uniform(-t["disturbance_amplitude"], t["disturbance_amplitude"]))
            disturbance = {"segment": seg, "amplitude": amp, "onset_s": 0.0, "duration_s": 0.01}
        # the environment reads its disturbance at reset; its own parser checks the pulse
        self.env.disturbance = self.env._parse_disturbance(disturbance)
        zlo, zhi = t["z_ref_range"]
        for attempt in range(MAX_DRAWS + 1):
            last = attempt == MAX_DRAWS
            varied = not last and rng.random() < t["params_probability"]
            self.env = self._varied if varied else self._nominal
            phase = 0.0
            if not last and rng.random() < t["start_phase_probability"]:
                phase = float(rng.uniform(*t["start_phase_range"]))
            env_seed = int(rng.integers(2**31))
            _, info = self.env.reset(seed=env_seed, options={"start_phase": phase})
            reach = reachable_range(info["x"], cgb_array(self.env.plant_cgb), self.u_lo, self.u_hi)
            if reach is not None and max(zlo, reach[0]) <= min(zhi, reach[1]):
                lo, hi = max(zlo, reach[0]), min(zhi, reach[1])
                break
            if last:  # the nominal toe-off swing: its reach is known to overlap the sweep
                lo, hi = zlo, zhi
        # the same seed again: the same plant and start state, now with the drawn target
        opts = {"z_ref": float(rng.uniform(lo, hi)), "start_phase": phase, **(options or {})}
        return self.env.reset(seed=env_seed, options=opts)

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.size != 1 or not math.isfinite(a[0]):
            raise ValueError(f"action must be one finite number in [-1, 1], got {action!r}")
        u = torque_of_action(a[0], self.u_lo, self.u_hi)
        obs, _, terminated, truncated, info = self.env.step(np.array([u], dtype=np.float32))
        reward = -self.task["torque_cost"] * (u / self.u_hi) ** 2 if self.u_hi > 0 else 0.0
        if terminated:
            miss = landing_miss(info)
            info["miss"], info["success"] = miss, abs(miss) <= self.SUCCESS_M
            reward -= min(abs(miss), 1.0) / self.task["miss_scale_m"]
        return obs, float(reward), terminated, truncated, info
