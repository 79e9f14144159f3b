"""Benchmarks (speed against a reference timed in the same run; commands, never tests):
``python -m tools.bench env|mpc|train``, ``python -m tools.bench.decisions``,
``python -m tools.bench.startup``, ``python -m tools.bench.med_rl``."""
