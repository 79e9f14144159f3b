"""Registers the environments with Gymnasium when Gymnasium is imported after ``exo_env``.

``import exo_env`` registers ``exo_env/KneeExo-v0`` and ``exo_env/MedSwing-v0`` (Gymnasium's
convention; ``gymnasium.make("exo_env:exo_env/KneeExo-v0")`` imports it first by itself). So
that ``import exo_env`` need not import Gymnasium (a fair part of a second, which tools that
never make an environment need not pay), it imports this tiny module when Gymnasium is not loaded
yet: an import hook (no Gymnasium, NumPy or numba import) that calls
:func:`exo_env.register_envs` right after the ``gymnasium`` package has finished importing.
Nothing of the project runs at interpreter start-up.
"""

from __future__ import annotations

import importlib.machinery
import sys


# A meta path finder by its protocol (``find_spec``), not a subclass of
# ``importlib.abc.MetaPathFinder``: importing ``importlib.abc`` loads ``importlib.resources``,
# ``typing`` and ``tempfile``, ≈ 38 ms at every interpreter start (python -m tools.bench.startup).
class _RegisterAfterGymnasium:
    def find_spec(self, fullname, path=None, target=None):  # noqa: D102
        if fullname != "gymnasium":
            return None
        sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is None or spec.loader is None:
            return spec
        loader = spec.loader
        exec_module = loader.exec_module

        def exec_then_register(module):
            exec_module(module)
            try:
                import exo_env

                exo_env.register_envs()
            except Exception:  # never break `import gymnasium` because of this package
                pass

        loader.exec_module = exec_then_register
        return spec


if "gymnasium" not in sys.modules and not any(isinstance(f, _RegisterAfterGymnasium) for f in sys.meta_path):
    sys.meta_path.insert(0, _RegisterAfterGymnasium())
