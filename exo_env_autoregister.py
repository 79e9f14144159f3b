"""Registers ``exo_env/KneeExo-v0`` with Gymnasium as soon as Gymnasium is imported.

Gymnasium 1.x no longer loads the ``gymnasium.envs`` entry points, so ``gymnasium.make
("exo_env/KneeExo-v0")`` in a fresh interpreter would not find the environment. The installed
``exo_env_autoregister.pth`` imports this tiny module at start-up; it only adds an import hook
(no Gymnasium, NumPy or numba import) that calls :func:`exo_env.register_envs` right after the
``gymnasium`` package has finished importing. The registration itself is lazy: it names the
environment class by string, so ``exo_env`` is loaded only by ``gymnasium.make``.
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
