"""The learner's network in torch, for training only (the controller decides with numpy).

An MLP with ReLU hidden layers over the standardised features, cross-entropy on the expert's
force level, Adam; warm-started from round to round (the same module and optimiser go on).
Optionally a **switch term** (``switch_penalty`` λ > 0): on the samples where the expert kept
the previous applied level, λ × the probability mass the policy puts off that level is added,
charging a level change the expert did not make.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.mlp_policy import Layers


def build(n_in: int, net_arch: tuple[int, ...], n_out: int, seed: int) -> Any:
    """``Sequential(Linear, ReLU, …, Linear)`` with torch's default initialisation drawn from ``seed``."""
    import torch

    torch.manual_seed(seed)
    mods: list[Any] = []
    width = n_in
    for k in net_arch:
        mods += [torch.nn.Linear(width, int(k)), torch.nn.ReLU()]
        width = int(k)
    mods.append(torch.nn.Linear(width, n_out))
    return torch.nn.Sequential(*mods)


def layers_of(net: Any) -> Layers:
    """The (W, b) float32 arrays of every Linear layer, in order (the numpy policy's layers)."""
    import torch

    return [
        (
            m.weight.detach().cpu().numpy().astype(np.float32).copy(),
            m.bias.detach().cpu().numpy().astype(np.float32).copy(),
        )
        for m in net
        if isinstance(m, torch.nn.Linear)
    ]


def switch_term(logits: Any, previous: Any, labels: Any, weights: Any = None) -> Any:
    """Mean over the batch of [label = previous] · (1 − p(previous)): the probability the policy
    puts off the previous applied level where the expert kept it (torch tensors; 0 where the
    expert changed the level or the previous level is unknown, ``previous`` < 0), each sample
    weighted by ``weights`` where given."""
    import torch

    kept = (labels == previous) & (previous >= 0)
    p_prev = torch.softmax(logits, dim=1).gather(1, previous.clamp(min=0)[:, None])[:, 0]
    term = kept.to(logits.dtype) * (1.0 - p_prev)
    return (term if weights is None else term * weights).mean()


def fit(
    net: Any,
    optimizer: Any,
    x: np.ndarray,
    y: np.ndarray,
    epochs: int,
    batch_size: int,
    generator: Any,
    on_epoch: Any = None,
    should_stop: Any = None,
    previous: np.ndarray | None = None,
    switch_penalty: float = 0.0,
    switch_weights: np.ndarray | None = None,
) -> float:
    """``epochs`` passes of minibatch cross-entropy over (x, y) in an order drawn from
    ``generator``; returns the last epoch's mean loss [nats]. ``on_epoch(epoch, loss)`` reports;
    ``should_stop()`` ends the run after the current epoch. With ``switch_penalty`` > 0 the
    loss adds λ · :func:`switch_term` (``previous``: each sample's previous applied level;
    ``switch_weights``: each sample's weight in it, None: 1)."""
    import torch

    xt = torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32))
    yt = torch.from_numpy(np.ascontiguousarray(y, dtype=np.int64))
    n = len(yt)
    lam = float(switch_penalty)
    if lam > 0.0:
        if previous is None or len(previous) != n:
            raise ValueError("the switch term needs each sample's previous applied level")
        pt = torch.from_numpy(np.ascontiguousarray(previous, dtype=np.int64))
        wt = None if switch_weights is None else torch.from_numpy(np.ascontiguousarray(switch_weights, np.float32))
    loss_fn = torch.nn.CrossEntropyLoss()
    net.train()
    mean = float("nan")
    for epoch in range(epochs):
        order = torch.randperm(n, generator=generator)
        total = 0.0
        for i in range(0, n, batch_size):
            idx = order[i : i + batch_size]
            optimizer.zero_grad(set_to_none=True)
            q = net(xt[idx])
            loss = loss_fn(q, yt[idx])
            if lam > 0.0:
                loss = loss + lam * switch_term(q, pt[idx], yt[idx], None if wt is None else wt[idx])
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(idx)
        mean = total / n
        if on_epoch is not None:
            on_epoch(epoch, mean)
        if should_stop is not None and should_stop():
            break
    net.eval()
    return mean


def agreement(net: Any, x: np.ndarray, y: np.ndarray, batch: int = 16384) -> float:
    """Share of samples whose argmax is the expert's level."""
    import torch

    hits = 0
    with torch.no_grad():
        for i in range(0, len(y), batch):
            q = net(torch.from_numpy(np.ascontiguousarray(x[i : i + batch], dtype=np.float32)))
            hits += int((q.argmax(1).numpy() == y[i : i + batch]).sum())
    return hits / max(1, len(y))
