"""The reference torque preview (``preview_torque``): M_req K control periods ahead, and the
harness building a policy's environment with it."""

from __future__ import annotations

import numpy as np
import pytest

from exo_env.env import KneeExoEnv
from exo_harness.harness import required_env_options


def test_torque_preview_is_the_reference_torque_k_steps_later() -> None:
    """knee_torque_ref_pK now equals knee_torque_ref K control periods later (the reference
    runs on the clock, whatever the actions), and the other entries are those of the
    environment without the torque preview."""
    from baselines.registry import make_controller

    n_prev = 4
    env = KneeExoEnv(preview_steps=n_prev, preview_torque=True, noise="none")
    plain = KneeExoEnv(preview_steps=n_prev, noise="none")
    names = env.observation_names
    assert names[5:8] == ("shank_angle_ref_p1", "shank_rate_ref_p1", "knee_torque_ref_p1")
    keep = [names.index(n) for n in plain.observation_names]
    now = names.index("knee_torque_ref")
    ahead = [names.index(f"knee_torque_ref_p{k}") for k in range(1, n_prev + 1)]
    obs, _ = env.reset(seed=5, options={"phase": 0.3})
    obs_plain, _ = plain.reset(seed=5, options={"phase": 0.3})
    # actions that do not follow the clock: a tracking controller's, every other one replaced by a
    # random valve command (random commands alone drive the piston to its stroke end within the
    # 0.3 s, sooner or later depending on the contact model, and end the episode)
    controller = make_controller("pd-fsa2")
    controller.reset(5, plain.describe())
    rng = np.random.default_rng(2)
    trace = [obs]
    for i in range(30):
        a = rng.integers(0, 2, size=4) if i % 2 else np.asarray(controller.act(obs_plain))
        obs, _, term, trunc, _ = env.step(a)
        obs_plain, *_ = plain.step(a)
        assert obs[keep].tobytes() == obs_plain.tobytes()
        trace.append(obs)
        assert not (term or trunc)
    trace = np.array(trace)
    torque = trace[:, now]
    assert np.ptp(torque) > 10.0  # the reference torque changes over these 0.3 s
    for k, j in enumerate(ahead, start=1):
        np.testing.assert_allclose(trace[:-k, j], torque[k:], rtol=1e-5, atol=1e-3)


def test_torque_preview_must_be_a_bool() -> None:
    with pytest.raises(ValueError, match="preview_torque"):
        KneeExoEnv(preview_torque="yes")


class _Wants:
    name = "wants"

    def __init__(self, opts: object) -> None:
        self.required_env_options = opts


def test_required_env_options() -> None:
    assert required_env_options(object()) == {}
    assert required_env_options(_Wants({"preview_torque": True})) == {"preview_torque": True}
    with pytest.raises(ValueError, match="required_env_options"):
        required_env_options(_Wants({"noise": "none"}))
    with pytest.raises(ValueError, match="required_env_options"):
        required_env_options(_Wants(["preview_torque"]))
