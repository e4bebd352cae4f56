"""A feature whose optional extra is missing says so in one line, naming the extra."""

from __future__ import annotations

import importlib.util

import pytest

from crane_gym import extras
from crane_gym.extras import MissingExtra, require


@pytest.fixture
def without(monkeypatch):
    """Make the given modules look uninstalled to :func:`crane_gym.extras.require`."""

    def hide(*modules):
        real = importlib.util.find_spec
        monkeypatch.setattr(
            extras.importlib.util, "find_spec", lambda name, *a: None if name in modules else real(name, *a)
        )

    return hide


def test_require_names_the_extra_and_the_missing_module(without):
    without("stable_baselines3")
    with pytest.raises(MissingExtra) as info:
        require("agents", "the agents package")
    message = str(info.value)
    assert message == (
        "the agents package needs the 'agents' extra: pip install 'crane-gym[agents]' "
        "(stable_baselines3 is missing)"
    )
    assert "\n" not in message
    require("lab", "the lab")  # installed here: no error


def test_the_command_without_the_lab_extra_prints_one_line(without, capsys):
    from crane_lab.cli import main

    without("matplotlib")
    assert main(["evaluate", "--env", "CraneGym/Crane1D-v0", "--policies", "zv", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        "crane-gym: error: the crane-gym command needs the 'lab' extra: pip install 'crane-gym[lab]' "
        "(matplotlib is missing)"
    )


def test_every_extra_is_declared_by_the_package():
    from pathlib import Path

    tomllib = pytest.importorskip("tomllib")

    project = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())["project"]
    declared = project["optional-dependencies"]
    assert set(extras.EXTRAS) <= set(declared)
    assert declared["all"] == ["crane-gym[agents,lab,video,distributed]"]


BASE_ONLY = """
import sys

EXTRAS = {"stable_baselines3", "sb3_contrib", "torch", "tensorboard", "rich", "yaml", "matplotlib",
          "rliable", "pandas", "casadi", "ray", "optuna", "moviepy", "imageio"}


class Uninstalled:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in EXTRAS:
            raise ImportError(f"{name} is not installed")
        return None


sys.meta_path.insert(0, Uninstalled())
import gymnasium as gym
import numpy as np

import baselines
import crane_gym

for env_id in crane_gym.ENV_IDS:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(env.action_space.sample())
env = gym.make("CraneGym/Crane1D-v0")
for name in ("zv", "time_optimal", "lqr", "mpc"):
    controller = baselines.make(name, env)
    obs, _ = env.reset(seed=0)
    controller.predict(obs, episode_start=np.array([True]))
try:
    import agents  # noqa: F401
except ImportError as exc:
    print("agents:", exc)
"""


def test_the_base_package_needs_no_extra(tmp_path):
    """The environments and the controllers with every extra's modules made unimportable."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", BASE_ONLY], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "agents: the agents package needs the 'agents' extra" in done.stdout
