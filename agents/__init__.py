"""Learned controllers for KneeExo-v0 (PPO, Stable-Baselines3)."""
