"""``python -m tools.fuzz``: a short seeded run finds nothing non-finite, nothing outside the observation
space and no exception, and its tally is reproducible from the seed."""

from __future__ import annotations

import json

import numpy as np

from exo_env.plant.hydraulics import HydraulicParams
from tools import fuzz as F


def test_short_fuzz_run_is_clean_and_reproducible(tmp_path, capsys):
    out = tmp_path / "fuzz.json"
    assert F.main(["--steps", "2000", "--steps-per-config", "400", "--seed", "3", "--json", str(out), "--quiet"]) == 0
    tally = json.loads(out.read_text())
    assert tally["steps"] >= 2000 and tally["configs"] >= 5
    assert tally["single_steps"] + tally["vector_substeps"] >= 2000
    for key in ("non_finite_obs", "non_finite_reward", "non_finite_info", "out_of_space_obs", "exceptions", "bad"):
        assert tally[key] == 0, key
    assert "OK: nothing non-finite" in capsys.readouterr().out
    # both front ends run clean. Which one a configuration uses is drawn from the seed's stream, which
    # the episodes also draw from (how soon they end depends on the plant and its contact model), so
    # a short run may draw one only (5 configurations, a quarter vector): the first seed that draws both
    for seed in range(3, 23):
        both = F.fuzz(2000, seed=seed, steps_per_config=400).to_dict()
        if both["single_steps"] > 0 and both["vector_substeps"] > 0:
            break
    assert both["single_steps"] > 0 and both["vector_substeps"] > 0
    for key in ("non_finite_obs", "non_finite_reward", "non_finite_info", "out_of_space_obs", "exceptions", "bad"):
        assert both[key] == 0, key
    first = F.fuzz(800, seed=4, steps_per_config=400)
    again = F.fuzz(800, seed=4, steps_per_config=400)
    assert first.to_dict() == again.to_dict()


def test_tally_counts_a_bad_observation():
    # the counter itself can fail: a NaN and an out-of-space observation are both counted
    from gymnasium import spaces

    t = F.Tally()
    space = spaces.Box(low=-1.0, high=1.0, shape=(2,), dtype=np.float32)
    hp = HydraulicParams()
    F._check_step(t, space, np.array([np.nan, 0.0], dtype=np.float32), 0.0, None, hp, True)
    F._check_step(t, space, np.array([2.0, 0.0], dtype=np.float32), float("inf"), None, hp, True)
    assert (t.non_finite_obs, t.out_of_space_obs, t.non_finite_reward, t.bad) == (1, 1, 1, 3)


def test_random_configurations_stay_inside_the_ranges():
    rng = np.random.default_rng(0)
    for _ in range(30):
        try:
            kw = F.random_config(rng)
        except ValueError:
            continue
        for group in ("hydraulics", "transmission", "leg", "contact"):
            if group in kw:
                type(kw[group]).from_mapping(kw[group].to_dict())  # validates every field again
        assert 1e-4 <= kw["dt"] <= 0.1 and 2 <= kw["pressure_rails"] <= 6


def test_action_streams_are_valid_commands():
    rng = np.random.default_rng(1)
    levels = np.array([[0, 0, 0, 0], [2, 2, 2, 2]])
    for kind in F.STREAMS:
        s = F.ActionStream(kind, rng, 3, levels)
        cmds = np.array([s.next() for _ in range(50)])
        assert cmds.shape == (50, 4) and cmds.min() >= 0 and cmds.max() <= 2
    toggle = F.ActionStream("toggle", rng, 2, levels)
    a, b = toggle.next(), toggle.next()
    assert np.all(a != b)  # every chamber switches every step
