"""``exo compile``: compile every compiled kernel of both environments, the contact fit and every
registered controller once, into numba's cache, in parallel processes (``harness.prepare``).

A fresh install compiles on its first run (tens of seconds); this command does it up front,
for example before a test suite whose worker processes would each compile the same code, or
before a timed benchmark. Nothing is run beyond one step of each controller.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import time
from collections.abc import Callable

import numpy as np


def compile_everything(jobs: int = 1, say: Callable[[str], None] = print) -> float:
    """Compile the knee exoskeleton's and MedSwing's kernels (MedSwing's recorded-gait plant
    too), their vector environments, every registered controller and the best-found search;
    returns the wall time [s]."""
    from exo_harness import registry as R
    from exo_harness.harness import _default_start_method, make_specs, prepare

    t0 = time.perf_counter()
    specs = []
    for env in R.ENV_IDS:
        names = R.controller_names(env)
        specs += make_specs(names, ["nominal"], [0], env=env, keep_trace=False)
    say(f"compiling both environments and {len(specs)} controller(s) with {jobs} process(es)")
    if jobs > 1:
        # MedSwing's recorded-gait plant and the contact fit need none of the kernels the runs
        # compile: a helper compiles them meanwhile. The vector environment and the best-found
        # search build on the knee exoskeleton's kernels: once the first check has compiled those
        # (prepare's warm code), the search goes to that helper and this process compiles the
        # vector environment, while prepare's own helper still compiles the controllers
        ctx = multiprocessing.get_context(_default_start_method())
        with concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
            independent = [pool.submit(_compile_gait_plant_and_contact_fit)]
            warm = [
                ("the best-found search (in a helper)", lambda: independent.append(pool.submit(_compile_search))),
                ("the vector environment (one and two threads)", _compile_vector_envs),
            ]
            prepare(specs, jobs, progress=lambda text: say(f"  {text}"), warm=warm)
            if len(independent) == 1:  # a warm cache: prepare compiled nothing, so no warm code ran
                say("  the vector environment, the best-found search (loaded from the cache)")
                independent.append(pool.submit(_compile_search))
                _compile_vector_envs()
            say("  MedSwing's recorded-gait plant, the contact fit and the best-found search (in a helper)")
            for fut in independent:
                fut.result()
    else:
        prepare(specs, jobs, progress=lambda text: say(f"  {text}"))
        say("  the vector environment, MedSwing's recorded-gait plant, the best-found search and the contact fit")
        _compile_vector_envs()
        _compile_gait_plant_and_contact_fit()
        _compile_search()
    return time.perf_counter() - t0


def _compile_vector_envs() -> None:
    """The knee exoskeleton's vector environment on one and on two threads (numba's parallel
    and serial batch kernels)."""
    import numba

    from exo_env.vector import KneeExoVecEnv

    for threads in sorted({1, min(2, int(numba.config.NUMBA_NUM_THREADS))}):
        vec = KneeExoVecEnv(2, n_threads=threads)
        vec.reset()
        vec.step(np.zeros((2, 4), dtype=np.int64))  # rail indices of the four chambers per sub-environment
        vec.close()


def _compile_gait_plant_and_contact_fit() -> None:
    """MedSwing's recorded-gait plant (``plant="gait"``, also the ``gait`` scenario's) and the
    contact fit's kernels (``exo fit-grf``, ``exo gait import``)."""
    from exo_env.med.env import MedSwingEnv
    from exo_env.plant.contact_fit import compile_kernels as compile_contact_fit

    env = MedSwingEnv(plant="gait")
    env.reset(seed=0)
    env.step(np.zeros(1, dtype=np.float32))  # no torque
    compile_contact_fit()


def _compile_search() -> None:
    """The best-found search's expansion kernel (on the knee exoskeleton's compiled kernels)."""
    from exo_harness.best_found import compile_search

    compile_search()
