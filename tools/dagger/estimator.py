"""Training of the learned tracking-error estimator (:mod:`agents.tracking_estimator`).

The inputs of each recorded step are those the feature builder gives the estimator at run time
(the observation, the measured signals, the noise levels: ``FeatureBuilder.estimator_inputs``),
rebuilt from the round's observations by a builder without an estimator; the targets are the
simulator's true tracking error (e, ė) at the same step (``RoundData.true_state``). The GRU
(PyTorch's ``nn.GRU``, one layer) runs over whole episodes (each from its first step, h = 0,
as at run time); the loss is the mean squared error of (e / 1°, ė / 10°/s). The head is then
rescaled to physical units and the arrays exported for the numpy/numba inference.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from agents.dagger import FeatureBuilder
from agents.tracking_estimator import GruEstimator
from tools.dagger.collect import RoundData, features_of

TARGET_SCALE = np.array([math.radians(1.0), math.radians(10.0)])  # 1°, 10°/s: both terms of the loss of order 1


def estimator_sequences(data: RoundData, builder: FeatureBuilder) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Per episode: the estimator's raw inputs (steps, n_in) and the true (e, ė) (steps, 2)."""
    if data.true_state is None:
        raise ValueError("the round's data hold no true tracking error (collected before the estimator existed)")
    f = features_of(data, builder).astype(np.float64)
    n = builder.estimator_inputs - data.noise.shape[1]
    u = np.concatenate([f[:, :n], data.noise], axis=1)
    starts = np.flatnonzero(data.starts).tolist() + [len(data)]
    xs = [u[a:b] for a, b in zip(starts[:-1], starts[1:]) if b > a]
    ys = [data.true_state[a:b] for a, b in zip(starts[:-1], starts[1:]) if b > a]
    return xs, ys


def fit_estimator(
    xs: list[np.ndarray],
    ys: list[np.ndarray],
    hidden: int,
    epochs: int,
    learning_rate: float,
    batch_episodes: int,
    seed: int,
    say: Callable[[str], None] = print,
    should_stop: Callable[[], bool] = lambda: False,
) -> tuple[GruEstimator, dict[str, Any]]:
    """The estimator fitted to the episodes ``xs`` (inputs) → ``ys`` (true e, ė); a quarter of
    the episodes (every fourth) is held out and its RMS errors reported (not used to stop)."""
    import torch

    gen = torch.Generator().manual_seed(int(seed))
    torch.manual_seed(int(seed))
    u_all = np.concatenate(xs)
    mean = u_all.mean(axis=0)
    std = u_all.std(axis=0)
    std[std < 1e-8] = 1.0  # a constant input (a fixed noise level, an unused flag) is left unscaled
    steps = max(len(x) for x in xs)

    def tensors(idx: list[int]) -> tuple[Any, Any, Any]:
        x = np.zeros((len(idx), steps, len(mean)), dtype=np.float32)
        y = np.zeros((len(idx), steps, 2), dtype=np.float32)
        m = np.zeros((len(idx), steps), dtype=np.float32)
        for r, i in enumerate(idx):
            n = len(xs[i])
            x[r, :n] = (xs[i] - mean) / std
            y[r, :n] = ys[i] / TARGET_SCALE
            m[r, :n] = 1.0
        return torch.from_numpy(x), torch.from_numpy(y), torch.from_numpy(m)

    held = [i for i in range(len(xs)) if i % 4 == 3]
    fit = [i for i in range(len(xs)) if i % 4 != 3] or held
    xf, yf, mf = tensors(fit)
    xh, yh, mh = tensors(held)
    gru = torch.nn.GRU(len(mean), int(hidden), batch_first=True)
    head = torch.nn.Linear(int(hidden), 2)
    params = list(gru.parameters()) + list(head.parameters())
    opt = torch.optim.Adam(params, lr=float(learning_rate))

    def loss_of(x: Any, y: Any, m: Any) -> Any:
        err = ((head(gru(x)[0]) - y) ** 2).sum(-1)
        return (err * m).sum() / m.sum()

    def held_rms() -> tuple[float, float]:
        with torch.no_grad():
            err = (head(gru(xh)[0]) - yh) ** 2
            rms = torch.sqrt((err * mh[..., None]).sum((0, 1)) / mh.sum()).numpy() * TARGET_SCALE
        return math.degrees(float(rms[0])), math.degrees(float(rms[1]))

    t0 = time.perf_counter()
    loss = float("nan")
    report = max(1, epochs // 5)
    for epoch in range(int(epochs)):
        order = torch.randperm(len(fit), generator=gen)
        for k in range(0, len(fit), int(batch_episodes)):
            b = order[k : k + int(batch_episodes)]
            step_loss = loss_of(xf[b], yf[b], mf[b])
            opt.zero_grad()
            step_loss.backward()
            opt.step()
            loss = float(step_loss.detach())
        if should_stop():
            break
        if (epoch + 1) % report == 0 or epoch + 1 == epochs:
            e_deg, de_deg = held_rms()
            say(
                f"  estimator epoch {epoch + 1}/{epochs}: loss {loss:.4f}, held-out RMS {e_deg:.3f}° / "
                f"{de_deg:.2f}°/s ({time.perf_counter() - t0:.0f} s)"
            )
    e_deg, de_deg = held_rms()
    scale = TARGET_SCALE.astype(np.float32)[:, None]
    arrays = {
        "weight_ih": gru.weight_ih_l0.detach().numpy(),
        "weight_hh": gru.weight_hh_l0.detach().numpy(),
        "bias_ih": gru.bias_ih_l0.detach().numpy(),
        "bias_hh": gru.bias_hh_l0.detach().numpy(),
        "head_weight": head.weight.detach().numpy() * scale,  # physical units: rad, rad/s
        "head_bias": head.bias.detach().numpy() * scale[:, 0],
        "input_mean": mean.astype(np.float32),
        "input_inv_std": (1.0 / std).astype(np.float32),
    }
    record = {
        "hidden": int(hidden),
        "inputs": len(mean),
        "episodes_fit": len(fit),
        "episodes_held_out": len(held),
        "epochs": int(epochs),
        "train_loss": loss,
        "held_out_rms_e_deg": round(e_deg, 4),
        "held_out_rms_de_deg_s": round(de_deg, 3),
        "fit_wall_s": round(time.perf_counter() - t0, 1),
    }
    return GruEstimator(arrays, "fitted estimator"), record
