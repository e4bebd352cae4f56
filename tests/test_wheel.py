"""The package as users install it: the wheel built from this tree, installed (not editable)
into a fresh virtual environment, used from a folder outside the repository: every id made,
a controller and a shipped agent run, ``crane-gym evaluate`` from the installed script.

The fresh environment takes the dependencies from the one running the tests (a path file
to its site-packages, whose own path files, among them the editable install's, it does not
read), so that nothing is downloaded; crane-gym itself comes only from the wheel."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHECK = """
import sys
import gymnasium as gym
import crane_gym, baselines
from agents import load_pretrained
assert "site-packages" in crane_gym.__file__ and "{root}" not in crane_gym.__file__, crane_gym.__file__
for env_id in crane_gym.ENV_IDS:
    gym.make(env_id).close()
env = gym.make("CraneGym/Crane1D-v0")
print("zv", crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=1, seed=0).summary["success"])
agent = load_pretrained("CraneGym/Crane1D-v0", "ppo")
print("ppo", crane_gym.evaluate(agent, env, n_episodes=1, seed=0).summary["success"])
print(gym.spec("CraneGym/Crane1DRobust-v0").to_json()[:40])
"""


def test_the_wheel_installs_and_runs_outside_the_repository(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)],
        check=True,
        capture_output=True,
    )
    (wheel,) = wheels.glob("crane_gym-*.whl")
    fresh = tmp_path / "fresh"
    venv.create(fresh, with_pip=True)
    python = fresh / "bin" / "python"
    site = Path(
        subprocess.run(
            [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
    )
    (site / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run(
        [python, "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)],
        check=True,
        capture_output=True,
    )
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{fresh / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    done = subprocess.run(
        [python, "-c", CHECK.format(root=ROOT)], cwd=outside, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert "zv 1.0" in done.stdout and "ppo 1.0" in done.stdout
    assert '{"id": "CraneGym/Crane1DRobust-v0"' in done.stdout
    cli = subprocess.run(
        [fresh / "bin" / "crane-gym", "evaluate", "--env", "CraneGym/Crane1D-v0", "--policies", "zv"]
        + ["--distances", "1.0", "--no-progress"],
        cwd=outside,
        env=env,
        capture_output=True,
        text=True,
    )
    assert cli.returncode == 0, cli.stderr[-3000:]
    assert "zv" in cli.stdout
