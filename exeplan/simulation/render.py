"""Pictures of a run: key frames as PNG, an animated GIF, and the interactive viewer.

Headless rendering needs an OpenGL context without a display: EGL (Mesa's ``libegl1`` +
``libegl-mesa0`` + ``libgl1-mesa-dri``) or OSMesa (``libosmesa6``). MuJoCo fixes its backend when
``mujoco`` is first imported, from ``MUJOCO_GL``; :func:`select_gl_backend` picks one that works (it
tries each in a child process, once) and must run before that import - :mod:`exeplan.simulation` calls
it with ``probe=False`` on import, and ``exeplan simulate --render`` calls it with ``probe=True``.

Examples
--------
>>> select_gl_backend(probe=False) in ("egl", "osmesa", "glfw", "glx", "")
True
"""

from __future__ import annotations

import ctypes.util
import os
import re
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

_PROBE = """
import mujoco
m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><light pos="0 0 2"/><geom size=".1"/></worldbody></mujoco>')
d = mujoco.MjData(m); mujoco.mj_forward(m, d)
r = mujoco.Renderer(m, 32, 32); r.update_scene(d); img = r.render(); r.close()
assert img.std() > 0
"""


def _probe(backend: str) -> bool:
    env = dict(os.environ, MUJOCO_GL=backend)
    env.pop("PYOPENGL_PLATFORM", None)
    try:
        return subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                              timeout=60).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def select_gl_backend(probe: bool = False) -> str:
    """Choose MuJoCo's OpenGL backend for off-screen rendering and put it into ``MUJOCO_GL``.

    A ``MUJOCO_GL`` the user set is kept. Otherwise, with a display (``DISPLAY``/``WAYLAND_DISPLAY``)
    the default (GLFW) is left alone; without one, EGL is preferred and OSMesa is the fallback. With
    ``probe=True`` each candidate is tried in a child process first, so that a broken EGL (e.g. no
    device) falls back to OSMesa. Has no effect once ``mujoco`` is imported; returns the backend in use.
    """
    chosen = os.environ.get("MUJOCO_GL")
    if chosen is not None or "mujoco" in sys.modules:
        return (chosen or "").lower()
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return ""
    candidates = [b for b, lib in (("egl", "EGL"), ("osmesa", "OSMesa")) if ctypes.util.find_library(lib)]
    for backend in candidates:
        if not probe or _probe(backend):
            os.environ["MUJOCO_GL"] = backend
            return backend
    return ""


def rendering_problem() -> str | None:
    """Why off-screen rendering cannot work here, or None if a backend is available."""
    if not (ctypes.util.find_library("EGL") or ctypes.util.find_library("OSMesa")):
        return ("neither libEGL nor libOSMesa is installed (Debian: libegl1 libegl-mesa0 libgl1-mesa-dri, "
                "or libosmesa6)")
    return None


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)[:80] or "plan"


@dataclass(frozen=True, slots=True)
class RenderConfig:
    """What to record: GIF frames per simulated second, image size (at most 480 x 360), camera.

    Software rendering (Mesa) costs about 50 ms a frame at the default size, so the GIF's rate is low.
    The cameras are ``overview`` (the whole cell) and ``board`` (a close-up of the board).
    """

    fps: float = 8.0
    width: int = 400
    height: int = 300
    camera: str = "overview"


class Recorder:
    """Records a run: a frame every ``1/fps`` simulated seconds for the GIF, and named key frames.

    Parameters
    ----------
    folder : Path
        Where ``<plan>_<nn>_<action>.png`` and ``<plan>.gif`` go.
    plan_id : str
        Names the files (made safe for file names).
    config : RenderConfig
        Frame rate, size and camera.
    """

    def __init__(self, folder: Path, plan_id: str, config: RenderConfig = RenderConfig()) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.name = _safe(str(plan_id))
        self.period = 1.0 / config.fps
        self.camera = config.camera
        self.size = (config.height, config.width)
        self.frames: list[Any] = []
        self.renderer: Any = None
        self.next_t = 0.0
        self.keys = 0
        self.files: list[Path] = []

    def attach(self, cell: Any) -> None:
        import mujoco

        self.renderer = mujoco.Renderer(cell.model, *self.size)

    def _render(self, cell: Any) -> Any:
        self.renderer.update_scene(cell.data, camera=self.camera)
        return self.renderer.render().copy()

    def tick(self, cell: Any) -> None:
        if self.renderer is not None and cell.data.time >= self.next_t:
            self.frames.append(self._render(cell))
            self.next_t = cell.data.time + self.period

    def key(self, cell: Any, label: str) -> None:
        if self.renderer is None:
            return
        import imageio.v3 as iio

        path = self.folder / f"{self.name}_{self.keys:02d}_{_safe(label)}.png"
        iio.imwrite(path, self._render(cell))
        self.files.append(path)
        self.keys += 1

    def finish(self) -> None:
        if not self.frames:
            return
        import imageio.v3 as iio

        path = self.folder / f"{self.name}.gif"
        # Pillow's GIF writer takes the frame duration in milliseconds: play at simulated speed.
        iio.imwrite(path, np.stack(self.frames), duration=round(self.period * 1000), loop=0)
        self.files.append(path)

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None


class ViewerSync:
    """Shows a run in ``mujoco.viewer`` at about real time; prints why not when there is no display."""

    def __init__(self, cell: Any) -> None:
        self.viewer: Any = None
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or sys.platform == "darwin"):
            print("exeplan simulate: --viewer needs a display (DISPLAY is not set); running without it",
                  file=sys.stderr)
            return
        try:
            import mujoco.viewer

            self.viewer = mujoco.viewer.launch_passive(cell.model, cell.data)
        except Exception as e:  # no GLFW, display refused, ...
            print(f"exeplan simulate: cannot open the viewer ({e}); running without it", file=sys.stderr)

    def close(self) -> None:
        if self.viewer is not None:
            self.viewer.close()
            self.viewer = None

    def chain(self, inner: Callable[[Any], None] | None) -> Callable[[Any], None]:
        import time

        start = [time.perf_counter(), None]

        def tick(cell: Any) -> None:
            if inner is not None:
                inner(cell)
            if self.viewer is not None and self.viewer.is_running():
                if start[1] is None:
                    start[1] = cell.data.time
                lag = (cell.data.time - start[1]) - (time.perf_counter() - start[0])
                if lag > 0:
                    time.sleep(lag)
                self.viewer.sync()

        return tick
