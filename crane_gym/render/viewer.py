"""The renderers behind an env's ``render_mode``: RGB frames (``"rgb_array"``) and an
interactive MuJoCo window (``"human"``), both drawing :mod:`crane_gym.render.mujoco_scene`."""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

from crane_gym.render.gl import RenderBackendError, has_display, select_gl_backend

RENDER_MODES = ("human", "rgb_array")


def check_human_display() -> None:
    """Raise :class:`RenderBackendError` when no window can be opened."""
    if not has_display():
        raise RenderBackendError(
            "render_mode='human' needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
            "use render_mode='rgb_array' to render off-screen"
        )


class HumanViewer:
    """MuJoCo's passive viewer showing the crane, paced to real time.

    Parameters
    ----------
    spec : SceneSpec
        The scene to build.
    fps : float
        Frames per second of the env (``1 / dt``); :meth:`render` waits to keep that pace.
    """

    def __init__(self, spec: Any, fps: float) -> None:
        check_human_display()
        select_gl_backend()
        import mujoco.viewer

        from crane_gym.render.mujoco_scene import CraneScene

        self.scene = CraneScene(spec)
        self._period = 1.0 / fps
        self._last = 0.0
        self._framed = False
        try:
            self._viewer = mujoco.viewer.launch_passive(
                self.scene.model, self.scene.data, show_left_ui=False, show_right_ui=False
            )
        except Exception as exc:
            raise RenderBackendError(f"could not open MuJoCo's viewer window: {exc}") from exc

    def render(self, state: Mapping[str, float]) -> None:
        """Show ``state``; returns ``None`` as Gymnasium's human mode does."""
        if not self._viewer.is_running():
            return None
        with self._viewer.lock():
            self.scene.pose(state)
            if not self._framed:  # frame once, then leave the camera to the user
                cam = self.scene.camera(state)
                v = self._viewer.cam
                v.lookat[:], v.distance = cam.lookat, cam.distance
                v.azimuth, v.elevation = cam.azimuth, cam.elevation
                self._framed = True
            self._viewer.user_scn.ngeom = 0
            self.scene.add_rope(self._viewer.user_scn, state)
        self._viewer.sync()
        wait = self._period - (time.perf_counter() - self._last)
        if wait > 0:
            time.sleep(wait)
        self._last = time.perf_counter()
        return None

    def close(self) -> None:
        """Close the window."""
        self._viewer.close()


def make_renderer(mode: str, env: Any, width: int = 640, height: int = 400) -> Any:
    """The renderer of ``mode`` for a crane env: a
    :class:`~crane_gym.render.mujoco_scene.CraneRenderer` or a :class:`HumanViewer`."""
    if mode not in RENDER_MODES:
        raise ValueError(f"render_mode {mode!r} is not supported; allowed: None, {', '.join(RENDER_MODES)}")
    from crane_gym.render.mujoco_scene import CraneRenderer, SceneSpec

    spec = SceneSpec.from_env(env)
    if mode == "human":
        return HumanViewer(spec, fps=1.0 / env.unwrapped.dt)
    return CraneRenderer(spec, width=width, height=height)
