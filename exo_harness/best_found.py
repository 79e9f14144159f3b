"""``exo best-found``: best-found valve sequences on a gait, by search over the true simulator.

A best-found sequence is found with everything a controller cannot have: the plant itself
(noise none, the simulator's own state) and the whole future of the episode. A beam search over
valve-command sequences on copies of the environment's state (``KneeExoEnv.get_state``) minimises

    J = Σ_k e_φ2,k² [deg²] + w_ė Σ_k ė_φ2,k² [(rad/s)²] + w_sw · n_F,sw + w_E · E_in [J]

over one episode (w_ė = 0 unless asked for: the rate term measures what tracking the rate
costs), optionally with a hard budget on the force switches (``max_switches``); each setting
gives one sequence, which is then **replayed through ``env.step`` from ``reset``** and scored
with the harness's metrics over the same rows as every controller run
(``exo_harness.metrics.run_metrics`` with the episode's ``n_steps``): the replayed score is
what is reported.

What it is, and what it is not: a sequence that was found is *reachable*, so its cost is an
upper bound on the optimal cost of that objective (the optimum is at least this good). It is
an achievable point and a target, not a limit: a better sequence may exist, so it is no lower
bound on what a controller can reach (a controller without the future or the true state will
usually do worse, but nothing proves that it must). ``exo compare --best-found`` and
``exo leaderboard`` show the points beside the controllers. The command was called
``exo oracle`` before; that name stays as an alias, and files of the old format still load.

The search (``beam_search``): at every control step each of the ``beam`` kept sequences is
extended by every valve command and stepped in the compiled environment step
(``env_kernel.env_step``, the same code as ``env.step``); the children are ranked by their cost
so far, and at most ``per_level`` of them ending on the same force level are kept, so the beam
holds different force histories rather than copies of one. An optional seed sequence (e.g. a
controller's commands) is kept in the beam throughout, so the result is never worse than it.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import json
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numba
import numpy as np

from exo_env import env_kernel as EK
from exo_env.env import DEFAULT_GAIT, KneeExoEnv
from exo_env.plant import kernel as K
from exo_harness.metrics import TRACKING_METRICS, run_metrics

BEST_FOUND_FORMAT = "exo-best-found/1"
LEGACY_FORMATS = ("exo-oracle/1",)  # files of `exo oracle`, the command's former name
# the (w_sw [deg²], w_E [deg²/J]) grid of a full run: switching weights for the switches front,
# energy weights (at a mild switching weight) for the energy front
DEFAULT_SWITCH_WEIGHTS = (0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.45, 0.5, 0.55, 0.7, 1.0, 1.1, 1.2, 1.5, 2.5, 4.0)
DEFAULT_ENERGY_WEIGHTS = (0.03, 0.1, 0.2, 0.3, 0.6, 1.0, 3.0)
ENERGY_FRONT_SWITCH_WEIGHT = 0.2
# The switching weight of a search under a switch budget B: about the weight at which the
# unconstrained search spends B switches on the shipped gait (w_sw 2.5 → 10, 1 → 14, 0.3 → 20,
# 0.15 → 24; log-interpolated), so that the cap shapes the sequence without being spent early
# (a small weight under a tight cap spends the budget in the first steps and loses the shank).
BUDGET_WEIGHT_TABLE = ((10, 2.5), (14, 1.0), (20, 0.3), (24, 0.15))


def budget_switch_weight(budget: int) -> float:
    """w_sw [deg² per switch] of the search under a budget of ``budget`` force switches."""
    b, w = zip(*BUDGET_WEIGHT_TABLE)
    return float(np.exp(np.interp(budget, b, np.log(w))))


DEFAULT_BEAM, DEFAULT_PER_LEVEL = 256, 24
INFO_RATE, INFO_RATE_REF = EK.INFO_SCALARS.index("shank_rate"), EK.INFO_SCALARS.index("shank_rate_ref")
QUICK = {"beam": 16, "per_level": 4, "switch_weights": (0.0, 0.3, 2.0), "energy_weights": (0.3,)}


# ------------------------------------------------------------------------------ compiled expansion
@numba.njit(cache=True, error_model="numpy")
def expand(
    S: np.ndarray,
    hist: np.ndarray,
    Z: np.ndarray,
    W: np.ndarray,
    n_parents: int,
    commands: np.ndarray,
    normals: np.ndarray,
    t0: float,
    PK: np.ndarray,
    E: np.ndarray,
    G: np.ndarray,
    code_table: np.ndarray,
    bounds: np.ndarray,
    obs: np.ndarray,
    cS: np.ndarray,
    chist: np.ndarray,
    cZ: np.ndarray,
    cW: np.ndarray,
    err_deg: np.ndarray,
    err_rate: np.ndarray,
    d_energy: np.ndarray,
    d_switch: np.ndarray,
    terminated: np.ndarray,
) -> None:
    """Child ``b * C + c`` = parent b stepped under ``commands[c]``: copies the parent's arrays
    into the child's and runs the environment's compiled step on them. Records the child's
    angle error [deg], rate error [rad/s], supply energy of the step [J], force switch (0/1) and
    termination."""
    n_cmd = commands.shape[0]
    for b in range(n_parents):
        for c in range(n_cmd):
            k = b * n_cmd + c
            cS[k, :] = S[b]
            chist[k, :, :] = hist[b]
            cZ[k, :] = Z[b]
            cW[k, :] = W[b]
            e0 = cS[k, K.S_E_IN]
            sw0 = cZ[k, EK.Z_COUNTERS + EK.N_FORCE_SWITCHES]
            EK.env_step(commands[c], normals, 0, t0, cS[k], chist[k], cZ[k], cW[k], PK, E, G, code_table, bounds, obs)
            err_deg[k] = cW[k, EK.W_R + EK.R_ERR_DEG]
            err_rate[k] = cW[k, EK.W_INFO + INFO_RATE] - cW[k, EK.W_INFO + INFO_RATE_REF]
            d_energy[k] = cS[k, K.S_E_IN] - e0
            d_switch[k] = cZ[k, EK.Z_COUNTERS + EK.N_FORCE_SWITCHES] - sw0
            terminated[k] = cW[k, EK.W_R + EK.R_TERMINATED] > 0.5


# ------------------------------------------------------------------------------ search
@dataclasses.dataclass
class SearchResult:
    """The best sequence of one search: commands (N × 4), its cost as the search computed it and
    the search's effort."""

    commands: np.ndarray
    cost: float
    n_expanded: int
    wall_time_s: float


def search_env(gait: str = DEFAULT_GAIT, **env_kwargs: Any) -> KneeExoEnv:
    """The environment the search runs on: the true simulator without measurement noise."""
    kwargs = {"gait": gait, "noise": "none", **env_kwargs}
    if kwargs["noise"] != "none":
        raise ValueError("the best-found search runs on the noise-free simulator (noise='none')")
    return KneeExoEnv(**kwargs)


def beam_search(
    env: KneeExoEnv,
    switch_weight: float,
    energy_weight: float,
    beam: int = DEFAULT_BEAM,
    per_level: int = DEFAULT_PER_LEVEL,
    n_steps: int | None = None,
    seed_commands: np.ndarray | None = None,
    progress: Callable[[int, int], None] | None = None,
    rate_weight: float = 0.0,
    max_switches: int | None = None,
) -> SearchResult:
    """Beam search for the command sequence minimising Σ e_φ2² [deg²] + ``rate_weight`` · Σ ė_φ2²
    [(rad/s)²] + ``switch_weight`` · n_F,sw + ``energy_weight`` · E_in [J] over ``n_steps`` steps
    (default: the episode) from ``env.reset(seed=0)``. ``seed_commands`` (n_steps × 4) is kept in
    the beam throughout (the result is no worse than it); ``progress(step, n_steps)`` is called
    after every step. ``max_switches``: a budget of force switches over the searched steps (a
    sequence that exceeds it is dropped), None for none."""
    for name, v in (("switch_weight", switch_weight), ("energy_weight", energy_weight), ("rate_weight", rate_weight)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
    if max_switches is not None and (
        isinstance(max_switches, bool) or not isinstance(max_switches, int) or max_switches < 0
    ):
        raise ValueError(f"max_switches must be None or an integer >= 0, got {max_switches!r}")
    if not (isinstance(beam, int) and beam >= 1 and isinstance(per_level, int) and per_level >= 1):
        raise ValueError(f"beam and per_level must be integers >= 1, got {beam!r}, {per_level!r}")
    t_start = time.perf_counter()
    env.reset(seed=0)
    root = env.get_state()
    n_steps = env.n_steps if n_steps is None else int(n_steps)
    if not 1 <= n_steps <= env.n_steps:
        raise ValueError(f"n_steps must lie in [1, {env.n_steps}] (the episode), got {n_steps}")
    commands = np.array(list(np.ndindex(*(env.hydraulics.n_rails,) * 4)), dtype=np.int64)[:, ::-1].copy()
    code_of = {tuple(c): i for i, c in enumerate(commands.tolist())}
    seed_idx = None
    if seed_commands is not None:
        seed = np.asarray(seed_commands, dtype=np.int64)
        if seed.shape != (n_steps, 4):
            raise ValueError(f"seed_commands must have shape ({n_steps}, 4), got {seed.shape}")
        try:
            seed_idx = np.array([code_of[tuple(c)] for c in seed.tolist()])
        except KeyError as exc:
            raise ValueError(f"seed_commands holds an invalid valve command {exc.args[0]}") from None
    n_cmd = len(commands)
    n_child = beam * n_cmd
    plant = env.plant
    class_of_cmd = plant.code_table[1]  # ``commands`` are enumerated in command-code order

    def blank(a: np.ndarray, n: int) -> np.ndarray:
        return np.zeros((n, *a.shape), dtype=a.dtype)

    S, hist, Z, W = (blank(getattr(root, k), beam) for k in ("S", "hist", "Z", "W"))
    S[0], hist[0], Z[0], W[0] = root.S, root.hist, root.Z, root.W
    cS, chist, cZ, cW = (blank(getattr(root, k), n_child) for k in ("S", "hist", "Z", "W"))
    err, err_r, d_e, d_sw = np.zeros(n_child), np.zeros(n_child), np.zeros(n_child), np.zeros(n_child)
    term = np.zeros(n_child, dtype=np.bool_)
    normals = np.zeros((1, 3))  # noise none: the draws are multiplied by 0
    obs = np.zeros(len(env.observation_names), dtype=np.float32)
    cost = np.zeros(beam)
    n_parents = 1
    parents = np.zeros((n_steps, beam), dtype=np.int64)
    chosen = np.zeros((n_steps, beam), dtype=np.int64)
    seed_slot_alive = seed_idx is not None
    n_expanded = 0
    for k in range(n_steps):
        expand(
            S,
            hist,
            Z,
            W,
            n_parents,
            commands,
            normals,
            root.t0,
            env._packed,
            root.E,
            plant.gait.table,
            plant.code_table,
            env._bounds,
            obs,
            cS,
            chist,
            cZ,
            cW,
            err,
            err_r,
            d_e,
            d_sw,
            term,
        )
        n = n_parents * n_cmd
        n_expanded += n
        child_cost = (
            np.repeat(cost[:n_parents], n_cmd)
            + err[:n] ** 2
            + rate_weight * err_r[:n] ** 2
            + switch_weight * d_sw[:n]
            + energy_weight * d_e[:n]
        )
        child_cost[term[:n]] = np.inf
        if max_switches is not None:  # the budget: the children's switch counts so far
            child_cost[cZ[:n, EK.Z_COUNTERS + EK.N_FORCE_SWITCHES] > max_switches] = np.inf
        keep: list[int] = []
        if seed_slot_alive:  # the seed sequence's child of slot 0 takes slot 0 again
            keep.append(int(seed_idx[k]))
            if not np.isfinite(child_cost[keep[0]]):
                seed_slot_alive = False
                keep = []
        counts: dict[int, int] = {}
        for j in np.argsort(child_cost, kind="stable"):
            if len(keep) >= beam or not np.isfinite(child_cost[j]):
                break
            if keep and j == keep[0] and seed_slot_alive:
                continue
            cls = int(class_of_cmd[j % n_cmd])
            if counts.get(cls, 0) >= per_level:
                continue
            counts[cls] = counts.get(cls, 0) + 1
            keep.append(int(j))
        if not keep:
            raise RuntimeError(
                f"best-found search: every sequence ended early by step {k} (the angle bound or the stroke)"
            )
        idx = np.array(keep)
        n_parents = len(idx)
        parents[k, :n_parents] = idx // n_cmd
        chosen[k, :n_parents] = idx % n_cmd
        S[:n_parents], hist[:n_parents], Z[:n_parents], W[:n_parents] = cS[idx], chist[idx], cZ[idx], cW[idx]
        cost[:n_parents] = child_cost[idx]
        if progress is not None:
            progress(k + 1, n_steps)
    best = int(np.argmin(cost[:n_parents]))
    seq = np.zeros(n_steps, dtype=np.int64)
    slot = best
    for k in range(n_steps - 1, -1, -1):
        seq[k] = chosen[k, slot]
        slot = parents[k, slot]
    return SearchResult(
        commands=commands[seq], cost=float(cost[best]), n_expanded=n_expanded, wall_time_s=time.perf_counter() - t_start
    )


# ------------------------------------------------------------------------------ replay and score
def compile_search() -> None:
    """Compile the search's expansion kernel (one step of a one-sequence beam) into numba's cache."""
    beam_search(search_env(), 0.0, 0.0, beam=1, per_level=1, n_steps=1)


def replay(env: KneeExoEnv, commands: np.ndarray) -> tuple[dict[str, Any], dict[str, np.ndarray], str]:
    """Run ``commands`` through ``env.step`` from ``env.reset(seed=0)`` and score the trace with
    the harness's metrics over the rows a controller's run is scored on (the episode's
    ``n_steps`` control periods from the reset on): (metrics, trace columns, terminated_by)."""
    from exo_harness.trace import TraceRecorder

    _, info = env.reset(seed=0)
    rec = TraceRecorder()
    rec.add(info)
    reason = ""
    for cmd in np.asarray(commands, dtype=np.int64):
        _, _, terminated, truncated, info = env.step(cmd)
        rec.add(info)
        if terminated or truncated:
            reason = info["terminated_by"]
            break
    trace = rec.columns()
    return run_metrics(trace, episode_steps=env.n_steps), trace, reason


def sequence_cost(
    trace: Mapping[str, np.ndarray], switch_weight: float, energy_weight: float, rate_weight: float = 0.0
) -> float:
    """The search's objective recomputed from a replayed trace: Σ e_φ2² [deg²] + w_ė Σ ė_φ2²
    [(rad/s)²] + w_sw n_F,sw + w_E E_in."""
    e = np.degrees(np.asarray(trace["shank_angle"]) - np.asarray(trace["shank_angle_ref"]))
    de = np.asarray(trace["shank_rate"]) - np.asarray(trace["shank_rate_ref"])
    return float(
        np.sum(e[1:] ** 2)
        + rate_weight * np.sum(de[1:] ** 2)
        + switch_weight * trace["n_force_switches"][-1]
        + energy_weight * trace["energy_in"][-1]
    )


@dataclasses.dataclass(frozen=True)
class SearchTask:
    """One point of the weight grid (picklable: runs in a worker process)."""

    switch_weight: float
    energy_weight: float
    gait: str
    env_kwargs: tuple[tuple[str, Any], ...]
    beam: int
    per_level: int
    n_steps: int | None
    rate_weight: float = 0.0
    max_switches: int | None = None


def run_task(task: SearchTask) -> dict[str, Any]:
    """Search one weight pair, replay the best sequence and score it (the reported numbers)."""
    env = search_env(task.gait, **dict(task.env_kwargs))
    args = (env, task.switch_weight, task.energy_weight, task.beam, task.per_level, task.n_steps)
    try:
        res = beam_search(*args, rate_weight=task.rate_weight, max_switches=task.max_switches)
    except RuntimeError:
        if task.max_switches is None:
            raise
        # every kept sequence spent the budget and lost the shank (a small beam): the search at
        # the same weight without the cap still gives a reachable point, marked as over budget
        res = beam_search(*args, rate_weight=task.rate_weight)
    metrics, trace, reason = replay(env, res.commands)
    replay_cost = sequence_cost(trace, task.switch_weight, task.energy_weight, task.rate_weight)
    return {
        "switch_weight": task.switch_weight,
        "energy_weight": task.energy_weight,
        "rate_weight": task.rate_weight,
        "max_switches": task.max_switches,
        "within_budget": None if task.max_switches is None else bool(metrics["n_force_switches"] <= task.max_switches),
        "metrics": {k: v for k, v in metrics.items() if not k.startswith("decision_")},
        "terminated_by": reason,
        "search_cost": res.cost,
        "replay_cost": replay_cost,
        "n_expanded": res.n_expanded,
        "search_time_s": res.wall_time_s,
        "commands": res.commands.tolist(),
    }


def pareto(points: Sequence[Mapping[str, Any]], x_key: str, y_key: str = "e_pos_rms_deg") -> list[int]:
    """Indices of the points not dominated in (x, y) (both lower-is-better), sorted by x."""
    order = sorted(range(len(points)), key=lambda i: (points[i]["metrics"][x_key], points[i]["metrics"][y_key]))
    front, best_y = [], math.inf
    for i in order:
        y = points[i]["metrics"][y_key]
        if y < best_y:
            front.append(i)
            best_y = y
    return front


def weight_grid(
    switch_weights: Sequence[float],
    energy_weights: Sequence[float],
    energy_switch_weight: float = ENERGY_FRONT_SWITCH_WEIGHT,
    budgets: Sequence[int] = (),
) -> list[tuple[float, float, int | None]]:
    """(w_sw, 0, None) for each switching weight, (energy_switch_weight, w_E, None) for each
    energy weight, then (``budget_switch_weight(B)``, 0, B) for each switch budget B."""
    grid = [(float(w), 0.0, None) for w in switch_weights]
    grid += [(float(energy_switch_weight), float(w), None) for w in energy_weights]
    grid += [(budget_switch_weight(int(b)), 0.0, int(b)) for b in budgets]
    return list(dict.fromkeys(grid))


def run_best_found(
    gait: str = DEFAULT_GAIT,
    switch_weights: Sequence[float] = DEFAULT_SWITCH_WEIGHTS,
    energy_weights: Sequence[float] = DEFAULT_ENERGY_WEIGHTS,
    beam: int = DEFAULT_BEAM,
    per_level: int = DEFAULT_PER_LEVEL,
    n_steps: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    jobs: int | None = None,
    progress: Callable[[int, int, Mapping[str, Any], float], None] | None = None,
    energy_switch_weight: float = ENERGY_FRONT_SWITCH_WEIGHT,
    rate_weight: float = 0.0,
    budgets: Sequence[int] = (),
) -> dict[str, Any]:
    """Every point of the grid (``weight_grid``: the weight pairs, then one search per switch
    budget in ``budgets``; in ``jobs`` worker processes, default: the CPU count), each with the
    rate weight ``rate_weight`` [deg² per (rad/s)²], replayed and scored; returns the
    best-found document (``BEST_FOUND_FORMAT``) with both fronts."""
    t0 = time.perf_counter()
    cpu0 = time.process_time()
    kwargs = dict(env_kwargs or {})
    # bad arguments fail here, before any worker starts; and the search is compiled (and
    # cached) once here rather than in every worker at the same time
    beam_search(search_env(gait, **kwargs), 0.0, 0.0, beam=1, per_level=1, n_steps=1, rate_weight=rate_weight)
    tasks = [
        SearchTask(
            ws,
            we,
            str(gait),
            tuple(sorted(kwargs.items())),
            int(beam),
            int(per_level),
            n_steps,
            float(rate_weight),
            budget,
        )
        for ws, we, budget in weight_grid(switch_weights, energy_weights, energy_switch_weight, budgets)
    ]
    jobs = min(len(tasks), os.cpu_count() or 1) if jobs is None else max(1, int(jobs))
    points: list[dict[str, Any] | None] = [None] * len(tasks)

    def done(i: int, point: dict[str, Any], n_done: int) -> None:
        points[i] = point
        if progress is not None:
            progress(n_done, len(tasks), point, time.perf_counter() - t0)

    if jobs == 1:
        for i, task in enumerate(tasks):
            done(i, run_task(task), i + 1)
    else:
        ctx = multiprocessing.get_context("spawn" if "torch" in sys.modules else None)
        with concurrent.futures.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            futures = {pool.submit(run_task, t): i for i, t in enumerate(tasks)}
            for n_done, fut in enumerate(concurrent.futures.as_completed(futures), start=1):
                done(futures[fut], fut.result(), n_done)
    pts = [p for p in points if p is not None]
    env = search_env(gait, **kwargs)
    return {
        "format": BEST_FOUND_FORMAT,
        "gait": env.gait_cycle.name,
        "env": {"noise": "none", **kwargs, "n_rails": env.hydraulics.n_rails, "dt": env.dt, "n_steps": env.n_steps},
        "objective": "sum_k e_phi2_k^2 [deg^2] + rate_weight * sum_k de_phi2_k^2 [(rad/s)^2] "
        "+ switch_weight * n_F,sw + energy_weight * E_in [J]",
        "rate_weight": float(rate_weight),
        "search": {
            "method": "beam",
            "beam": int(beam),
            "per_level": int(per_level),
            "n_steps": n_steps or env.n_steps,
            "budgets": [int(b) for b in budgets],
        },
        "points": pts,
        "front_switches": pareto(pts, "n_force_switches"),
        "front_energy": pareto(pts, "energy_in_j"),
        "wall_time_s": time.perf_counter() - t0,
        "cpu_time_s_main": time.process_time() - cpu0,
        "jobs": jobs,
    }


# ------------------------------------------------------------------------------ files
CSV_COLUMNS = (
    "switch_weight",
    "energy_weight",
    "rate_weight",
    "max_switches",
    *TRACKING_METRICS,
    "on_switch_front",
    "on_energy_front",
    "terminated_by",
)


def write_best_found(doc: Mapping[str, Any], out_dir: str | Path, figure: bool = True) -> list[Path]:
    """``best_found.json`` (the document), ``best_found.csv`` (one row per point) and ``best_found.png``."""
    from exo_harness.jsonable import jsonable
    from exo_harness.trace import write_csv_atomic, write_text_atomic

    out = Path(out_dir)
    paths = [write_text_atomic(out / "best_found.json", json.dumps(jsonable(doc), indent=1) + "\n")]
    fs, fe = set(doc["front_switches"]), set(doc["front_energy"])
    rows = []
    for i, p in enumerate(doc["points"]):
        m = p["metrics"]
        rows.append(
            [
                p["switch_weight"],
                p["energy_weight"],
                p.get("rate_weight", 0.0),
                "" if p.get("max_switches") is None else p["max_switches"],
                *(m[k] for k in TRACKING_METRICS),
                int(i in fs),
                int(i in fe),
                p["terminated_by"],
            ]
        )
    paths.append(write_csv_atomic(out / "best_found.csv", list(CSV_COLUMNS), rows))
    if figure:
        paths.append(plot_best_found(doc, out / "best_found.png"))
    return paths


def plot_best_found(doc: Mapping[str, Any], path: str | Path) -> Path:
    """The two fronts of best-found points: e_φ2,rms against n_F,sw and against E_in (all points grey)."""
    from exo_harness.figures import finish_figure, pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    pts = doc["points"]
    for ax, key, front, label in (
        (axes[0], "n_force_switches", doc["front_switches"], "force switches n_F,sw"),
        (axes[1], "energy_in_j", doc["front_energy"], "supply energy E_in [J]"),
    ):
        ax.plot(
            [p["metrics"][key] for p in pts],
            [p["metrics"]["e_pos_rms_deg"] for p in pts],
            "o",
            color="0.7",
            ms=4,
            label="searched weights",
        )
        ax.plot(
            [pts[i]["metrics"][key] for i in front],
            [pts[i]["metrics"]["e_pos_rms_deg"] for i in front],
            "o-",
            color="C3",
            ms=5,
            label="best-found front (replayed; reachable)",
        )
        ax.set_xlabel(label)
        ax.set_ylabel("e_φ2,rms [deg]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return finish_figure(
        fig,
        path,
        f"Best-found sequences on {doc['gait']} (true simulator, noise none, beam {doc['search']['beam']})",
    )


BEST_FOUND_LABEL = (
    "best-found sequences (search on the true simulator, noise none, the future known; reachable points, "
    "not a controller)"
)


POINT_KEYS = TRACKING_METRICS


def best_found_summary(doc: Mapping[str, Any], source: str) -> dict[str, Any]:
    """What the comparison keeps of a best-found file: its settings and its fronts' points."""
    pts = doc["points"]

    def pick(idx: Sequence[int]) -> list[dict[str, Any]]:
        return [
            {
                "switch_weight": pts[i]["switch_weight"],
                "energy_weight": pts[i]["energy_weight"],
                "max_switches": pts[i].get("max_switches"),
                **{k: pts[i]["metrics"][k] for k in POINT_KEYS},
            }
            for i in idx
        ]

    return {
        "source": source,
        "label": BEST_FOUND_LABEL,
        "gait": doc["gait"],
        "search": doc.get("search", {}),
        "all_points": pick(range(len(pts))),
        "front_switches": pick(doc["front_switches"]),
        "front_energy": pick(doc["front_energy"]),
    }


def load_best_found(path: str | Path) -> dict[str, Any]:
    """A ``best_found.json`` written by ``exo best-found`` (or an ``oracle.json`` of its former
    name; a directory: the file inside it). JSON only; errors name the file."""
    path = Path(path)
    if path.is_dir():
        path = next(
            (path / n for n in ("best_found.json", "oracle.json") if (path / n).is_file()), path / "best_found.json"
        )
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a readable best_found.json ({exc})") from None
    formats = (BEST_FOUND_FORMAT, *LEGACY_FORMATS)
    if not isinstance(doc, dict) or doc.get("format") not in formats or not isinstance(doc.get("points"), list):
        raise ValueError(f"{path}: not a best-found file of format {BEST_FOUND_FORMAT!r} (written by `exo best-found`)")
    return doc


def front_near(doc: Mapping[str, Any], switches: float) -> dict[str, Any] | None:
    """The switches-front point whose n_F,sw is nearest ``switches`` (None without points)."""
    front = [doc["points"][i] for i in doc["front_switches"]]
    if not front:
        return None
    return min(front, key=lambda p: abs(p["metrics"]["n_force_switches"] - switches))
