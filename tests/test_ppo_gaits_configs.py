"""The gait-library PPO configurations (configs/ppo_gaits*.yaml) load, and train on exactly the
library's train split: no test walker may leak into training."""

from pathlib import Path

import pytest

from agents.ppo_config import load_config
from exo_env.gait.library import gaits_in_split

CONFIGS = sorted((Path(__file__).resolve().parents[1] / "configs").glob("ppo_gaits*.yaml"))


def test_there_are_gait_library_configs() -> None:
    assert len(CONFIGS) >= 2, [p.name for p in CONFIGS]


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_gait_library_config_loads_and_samples_only_the_train_split(path: Path) -> None:
    cfg = load_config(path)
    gaits = cfg.env["randomize"]["gaits"]
    assert sorted(gaits) == sorted(gaits_in_split("train"))
    assert not set(gaits) & set(gaits_in_split("test"))
    assert cfg.env["gait"] in gaits
    assert f"--config configs/{path.name}" in path.read_text()  # the file names its own command


def test_the_polish_config_resumes_its_base_run() -> None:
    """``ppo_gaits_pt_w5_polish.yaml`` continues ``ppo_gaits_pt_w5.yaml``'s run (``--resume``):
    only the keys a resumed run may change differ, and the run is longer."""
    from agents.ppo import _changed_keys

    root = Path(__file__).resolve().parents[1] / "configs"
    base, polish = load_config(root / "ppo_gaits_pt_w5.yaml"), load_config(root / "ppo_gaits_pt_w5_polish.yaml")
    assert _changed_keys(base, polish) == []
    assert polish.total_timesteps > base.total_timesteps
    assert polish.ppo["learning_rate_final"] == 0.0 and base.ppo["learning_rate_final"] is None
