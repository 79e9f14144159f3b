"""Tools that rebuild the shipped gait library from its raw recordings (``exo gait import`` commands)."""
