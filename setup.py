"""Build hooks: copy the shipped ``configs/`` and ``data/`` into the package
(``exo_env/_shipped``) and the trained policies into ``agents/policies``, so that a regular,
non-editable install finds them. (Nothing runs at interpreter start-up: the environments are
registered by ``import exo_env``, Gymnasium's convention.)"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).parent


class BuildPyWithShippedFiles(build_py):
    def run(self) -> None:
        super().run()
        build = Path(self.build_lib)
        for name in ("configs", "data"):
            target = build / "exo_env" / "_shipped" / name
            if target.exists():
                shutil.rmtree(target)
            shutil.copytree(HERE / name, target)
        policies = HERE / "agents" / "policies"
        if policies.is_dir():  # the shipped trained policies (zip, statistics, provenance)
            target = build / "agents" / "policies"
            if target.exists():
                shutil.rmtree(target)
            shutil.copytree(policies, target)


setup(cmdclass={"build_py": BuildPyWithShippedFiles})
