"""Choice of MuJoCo's OpenGL backend, made before :mod:`mujoco` is first imported.

MuJoCo reads ``MUJOCO_GL`` once, when it is imported. Every module of this package that
imports :mod:`mujoco` calls :func:`select_gl_backend` first, so that a machine without a
display renders off-screen through EGL (Mesa's EGL works without an X server) instead of
failing to open a GLFW window. A value the user has set is never changed.
"""

from __future__ import annotations

import os
import platform
import sys

#: Values of ``MUJOCO_GL`` MuJoCo accepts on Linux, for the error message.
LINUX_BACKENDS = ("egl", "osmesa", "glfw", "glx")


class RenderBackendError(RuntimeError):
    """No OpenGL backend could be loaded for MuJoCo's renderer."""


def has_display() -> bool:
    """Whether a window can be opened: always on macOS and Windows, on Linux only with an X
    or Wayland display."""
    if platform.system() != "Linux":
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def select_gl_backend() -> str:
    """Set ``MUJOCO_GL=egl`` when there is no display and the user chose nothing.

    Does nothing once :mod:`mujoco` is imported (its choice is made then) or when
    ``MUJOCO_GL`` is already set.

    Returns
    -------
    str
        The backend in force for the next import of :mod:`mujoco`: the value of
        ``MUJOCO_GL``, or ``""`` for MuJoCo's own default (GLFW).
    """
    if "mujoco" not in sys.modules and "MUJOCO_GL" not in os.environ and not has_display():
        os.environ["MUJOCO_GL"] = "egl"
    return os.environ.get("MUJOCO_GL", "")


def backend_error(exc: BaseException) -> RenderBackendError:
    """A :class:`RenderBackendError` that says which backend failed and what to try."""
    chosen = os.environ.get("MUJOCO_GL", "") or "glfw (MuJoCo's default)"
    hint = (
        "set MUJOCO_GL to one of " + ", ".join(LINUX_BACKENDS) + " before importing crane_gym "
        "(egl needs libEGL, e.g. Mesa's libegl1; osmesa needs libosmesa6; glfw and glx need a display)"
        if platform.system() == "Linux"
        else "set MUJOCO_GL (glfw, or cgl on macOS, wgl on Windows) before importing crane_gym"
    )
    return RenderBackendError(
        f"no OpenGL backend could be loaded for MuJoCo (MUJOCO_GL={chosen}): {exc}; {hint}"
    )
