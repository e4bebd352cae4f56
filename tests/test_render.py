"""Rendering: MuJoCo frames of every crane, the payload's pixels following its swing, a
recorded video, and the choice of the GL backend."""

from __future__ import annotations

import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from crane_gym.render.gl import RenderBackendError

CRANES = [
    ("CraneGym/Crane1D-v0", {}),
    ("CraneGym/Crane2D-v0", {}),
    ("CraneGym/HoistCrane-v0", {}),
    ("CraneGym/HoistCrane-v0", {"axes": 2}),
    ("CraneGym/PathPendulum-v0", {}),
    ("CraneGym/Crane1DFlexible-v0", {}),
    ("CraneGym/Crane1D-v0", {"backend": "mujoco"}),
]


def payload_mask(frame: np.ndarray) -> np.ndarray:
    """Pixels of the orange payload (red high, green about half of it, blue low)."""
    r, g, b = (frame[..., k].astype(float) for k in range(3))
    return (r > 100) & (g > 0.2 * r) & (g < 0.65 * r) & (b < 0.3 * r)


def centroid(frame: np.ndarray) -> np.ndarray:
    rows, cols = np.nonzero(payload_mask(frame))
    assert len(rows) > 30, "the payload is not in the frame"
    return np.array([cols.mean(), rows.mean()])


@pytest.mark.parametrize("env_id, kwargs", CRANES)
def test_rgb_frames_of_every_crane(env_id, kwargs):
    env = gym.make(env_id, render_mode="rgb_array", width=320, height=200, **kwargs)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (200, 320, 3) and frame.dtype == np.uint8
    assert payload_mask(frame).sum() > 30
    # Not a blank image: sky, floor, steel and payload make several distinct colours.
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50
    env.close()


def test_payload_pixels_follow_the_swing():
    """Over a free swing the payload's image moves left and right with its position in
    the world (the side camera shows ``+x`` to the right)."""
    env = gym.make("CraneGym/Crane1D-v0", render_mode="rgb_array", width=320, height=200)
    env.reset(seed=0, options={"distance": 1.0, "initial_swing": 0.2})
    xs, cols, rows = [], [], []
    for k in range(60):  # about one period (2.56 s)
        if k % 3 == 0:
            c = centroid(env.render())
            cols.append(c[0])
            rows.append(c[1])
            xs.append(env.unwrapped.state_dict()["payload_x"])
        env.step(np.zeros(1, dtype=np.float32))  # acceleration 0: the trolley stays put
    xs, cols = np.array(xs), np.array(cols)
    assert np.ptp(cols) > 20  # pixels
    assert np.corrcoef(xs, cols)[0, 1] > 0.99
    # The payload is lowest at the bottom of the swing: image row largest near x = trolley.
    assert rows[int(np.argmin(np.abs(xs)))] >= max(rows) - 1.5
    env.close()


def test_swing_out_of_plane_and_hoisting_move_the_payload_on_screen():
    env = gym.make("CraneGym/Crane2D-v0", render_mode="rgb_array", width=320, height=200)
    env.reset(seed=0, options={"target": (1.0, 1.0)})
    still = centroid(env.render())
    env.reset(seed=0, options={"target": (1.0, 1.0), "initial_swing": (0.0, 0.3)})
    tilted = centroid(env.render())
    assert np.linalg.norm(tilted - still) > 5
    env.close()
    env = gym.make("CraneGym/HoistCrane-v0", render_mode="rgb_array", width=320, height=200)
    env.reset(seed=0, options={"distance": 1.0, "initial_length": 1.0, "target_length": 2.0})
    short = centroid(env.render())
    env.reset(seed=0, options={"distance": 1.0, "initial_length": 2.5, "target_length": 2.0})
    long = centroid(env.render())
    assert long[1] - short[1] > 20  # a longer rope hangs the payload lower (larger row)
    env.close()


def test_record_video(tmp_path):
    import imageio  # the "video" extra, part of the "test" extra too

    env = gym.make("CraneGym/Crane1D-v0", render_mode="rgb_array", width=320, height=192)
    folder = tmp_path / "videos"
    env = gym.wrappers.RecordVideo(env, str(folder), episode_trigger=lambda i: True, disable_logger=True)
    env.reset(seed=0, options={"distance": 0.5, "initial_swing": 0.1})
    for _ in range(30):
        env.step(np.array([0.5], dtype=np.float32))
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert len(videos) == 1
    reader = imageio.get_reader(videos[0])
    frames = [f for f in reader]
    reader.close()
    assert len(frames) == 31 and frames[0].shape == (192, 320, 3)
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).mean() > 0.1


def test_render_without_mode_warns_and_returns_none():
    env = gym.make("CraneGym/Crane1D-v0", disable_env_checker=True)
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.unwrapped.render() is None


def test_human_mode_without_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    from crane_gym.envs.crane1d import Crane1DEnv

    with pytest.raises(RenderBackendError, match="needs a display"):
        Crane1DEnv(render_mode="human")


def _python(code: str, **env: str) -> subprocess.CompletedProcess:
    clean = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY")}
    return subprocess.run(
        [sys.executable, "-c", code], env={**clean, **env}, capture_output=True, text=True, timeout=60
    )


@pytest.mark.skipif(sys.platform != "linux", reason="the automatic EGL choice is made on Linux")
def test_egl_is_chosen_without_a_display_and_a_user_choice_is_kept():
    code = "import os, crane_gym.render.mujoco_scene; print(os.environ.get('MUJOCO_GL'))"
    assert _python(code).stdout.strip() == "egl"
    assert _python(code, MUJOCO_GL="glfw").stdout.strip() == "glfw"


@pytest.mark.skipif(sys.platform != "linux", reason="GLFW's failure without a display is Linux's")
def test_a_backend_that_cannot_load_gives_a_clear_error():
    code = (
        "import gymnasium as gym, crane_gym\n"
        "env = gym.make('CraneGym/Crane1D-v0', render_mode='rgb_array'); env.reset(seed=0)\n"
        "from crane_gym.render.gl import RenderBackendError\n"
        "try:\n    env.render()\nexcept RenderBackendError as e:\n    print('ERR', e)\n"
    )
    out = _python(code, MUJOCO_GL="glfw").stdout
    assert "ERR no OpenGL backend could be loaded for MuJoCo (MUJOCO_GL=glfw)" in out
    assert "egl" in out
