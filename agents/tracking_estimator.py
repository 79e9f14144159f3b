"""A learned estimator of the tracking error: a GRU over the measured signals, read by ``dagger``.

Under large measurement noise the expert (``mpc-long``) decides on its Kalman estimate of the
shank's tracking error, which uses the nominal model and the applied forces; a policy that sees
only the raw measurements and their recent differences recovers only part of it (on the
validation walkers under large noise a linear map of ``dagger``'s features estimates the angle
error with 0.44° RMS, the Kalman filter with 0.30°, the measurement itself is 1.8° off:
``python -m tools.studies.tracking_estimation``, ``agents/policies/dagger/variants.md``). This
estimator learns that filter from simulation: a GRU (one layer, hidden size H) reads, per control
period, the observation, the builder's measured signals (the actuator torque of the applied
level among them) and the description's noise levels, and a linear head gives
(ê [rad], ê̇ [rad/s]), trained by regression on the simulator's *true* tracking error
(``tools/dagger/estimator.py``). At run time it sees only what the policy sees; the true state
is a training target, never an input.

The GRU is PyTorch's (gates r, z, n in that order)::

    r = σ(W_ir x + b_ir + W_hr h + b_hr),   z = σ(W_iz x + b_iz + W_hz h + b_hz)
    n = tanh(W_in x + b_in + r ⊙ (W_hn h + b_hn)),   h' = (1 − z) ⊙ n + z ⊙ h

with x the standardised input ((u − mean) · inv_std); h starts at 0 in each episode.
``estimator_weights.npz`` holds the arrays (``allow_pickle=False``): ``weight_ih`` (3H, n_in),
``weight_hh`` (3H, H), ``bias_ih``, ``bias_hh`` (3H), ``head_weight`` (2, H), ``head_bias`` (2)
(the head in physical units), ``input_mean``, ``input_inv_std`` (n_in), float32, and
``format_version``.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numba
import numpy as np

ESTIMATOR_FILE = "estimator_weights.npz"
ESTIMATOR_FORMAT = 1
ARRAYS = ("weight_ih", "weight_hh", "bias_ih", "bias_hh", "head_weight", "head_bias", "input_mean", "input_inv_std")
OUTPUTS = ("e", "de")  # ê [rad], ê̇ [rad/s]


class GruEstimator:
    """The estimator's arrays (float32) and its hidden state; :meth:`reset` per episode,
    :meth:`step` per control period (``u``: the raw inputs, float64) returns (ê, ê̇) and
    updates ``h``. The compiled path is :func:`gru_step`, which :class:`agents.dagger.FeatureBuilder`
    calls directly."""

    def __init__(self, arrays: dict[str, np.ndarray], where: str = "estimator") -> None:
        missing = [k for k in ARRAYS if k not in arrays]
        if missing:
            raise ValueError(f"{where}: missing arrays {missing}")
        a = {k: np.ascontiguousarray(arrays[k], dtype=np.float32) for k in ARRAYS}
        three_h, n_in = a["weight_ih"].shape if a["weight_ih"].ndim == 2 else (0, 0)
        h = three_h // 3
        shapes = {
            "weight_ih": (3 * h, n_in),
            "weight_hh": (3 * h, h),
            "bias_ih": (3 * h,),
            "bias_hh": (3 * h,),
            "head_weight": (len(OUTPUTS), h),
            "head_bias": (len(OUTPUTS),),
            "input_mean": (n_in,),
            "input_inv_std": (n_in,),
        }
        if h < 1 or three_h != 3 * h:
            raise ValueError(f"{where}: weight_ih must be (3H, n_in), got {a['weight_ih'].shape}")
        for k, shape in shapes.items():
            if a[k].shape != shape:
                raise ValueError(f"{where}: {k} has shape {a[k].shape}, expected {shape}")
            if not np.all(np.isfinite(a[k])):
                raise ValueError(f"{where}: {k} holds non-finite values")
        self.arrays = a
        self.n_hidden, self.n_inputs = h, n_in
        self.h = np.zeros(h, dtype=np.float32)
        self._x = np.zeros(n_in, dtype=np.float32)
        self._gates = np.zeros((2, 3 * h), dtype=np.float32)

    def reset(self) -> None:
        self.h[:] = 0.0

    def step(self, u: np.ndarray) -> np.ndarray:
        """(ê [rad], ê̇ [rad/s]) after the inputs ``u`` of this period (float64)."""
        out = np.zeros(len(OUTPUTS))
        gru_step(np.asarray(u, dtype=np.float64), self.h, self._x, self._gates, out, *self.compiled_arrays())
        return out

    def compiled_arrays(self) -> tuple[np.ndarray, ...]:
        a = self.arrays
        return tuple(a[k] for k in ARRAYS)

    def save(self, path: str | Path) -> Path:
        """``estimator_weights.npz`` (arrays only), written atomically."""
        path = Path(path)
        tmp = path.with_name(f".{path.stem}.tmp.npz")
        try:
            with open(tmp, "wb") as f:
                np.savez(f, format_version=np.array(ESTIMATOR_FORMAT), **self.arrays)
            tmp.replace(path)
        finally:
            if tmp.exists():
                tmp.unlink()
        return path

    @classmethod
    def load(cls, path: str | Path) -> GruEstimator:
        """From ``estimator_weights.npz`` (``allow_pickle=False``); ValueError naming the file."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
        except (OSError, ValueError, zipfile.BadZipFile) as exc:
            raise ValueError(f"{path}: not an estimator weights file ({str(exc).splitlines()[0]})") from None
        if int(data.get("format_version", -1)) != ESTIMATOR_FORMAT:
            raise ValueError(
                f"{path}: format_version {data.get('format_version')}, this version reads {ESTIMATOR_FORMAT}"
            )
        return cls(data, str(path))


@numba.njit(cache=True, error_model="numpy", boundscheck=False)
def gru_step(u, h, x, gates, out, w_ih, w_hh, b_ih, b_hh, w_o, b_o, mean, inv_std):  # pragma: no cover - compiled
    """One period of the GRU, in place: ``h`` (float32, H) ← h' for the raw inputs ``u``
    (float64, n_in); ``out`` (float64, 2) ← the head's (ê, ê̇). ``x`` (n_in) and ``gates``
    (2, 3H) are float32 scratch (the input and the hidden state's gate products)."""
    n_in = x.shape[0]
    n_h = h.shape[0]
    for i in range(n_in):
        x[i] = np.float32((u[i] - mean[i]) * inv_std[i])
    gi = gates[0]
    gh = gates[1]
    for j in range(3 * n_h):
        s = b_ih[j]
        for i in range(n_in):
            s += w_ih[j, i] * x[i]
        gi[j] = s
        t = b_hh[j]
        for i in range(n_h):
            t += w_hh[j, i] * h[i]
        gh[j] = t
    for j in range(n_h):
        r = 1.0 / (1.0 + np.exp(-(gi[j] + gh[j])))
        z = 1.0 / (1.0 + np.exp(-(gi[n_h + j] + gh[n_h + j])))
        n = np.tanh(gi[2 * n_h + j] + r * gh[2 * n_h + j])
        h[j] = np.float32((1.0 - z) * n + z * h[j])
    for k in range(out.shape[0]):
        s = b_o[k]
        for j in range(n_h):
            s += w_o[k, j] * h[j]
        out[k] = s
