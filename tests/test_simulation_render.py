"""Rendering: key frames are non-blank PNGs and the run's GIF exists, with a headless backend.

Rendering runs in a child process per backend, because MuJoCo fixes its OpenGL backend (MUJOCO_GL) when
it is first imported, and other tests import it without one.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

_SCRIPT = """
import json, sys
sys.path.insert(0, {tests!r})
from sim_plans import plan, step
from exeplan.simulation import validate_plan
from exeplan.simulation.render import RenderConfig
r = validate_plan(plan("clean", [step("CleanSpot", "center", "cloth")], {{"spots": {{"center": {{"dirty": True}}}}}},
                       pid="render me"), render_dir={out!r}, render_config=RenderConfig(fps=3, width=320, height=240))
print(json.dumps({{"success": r.success, "failure": r.failure}}))
"""


def _render(backend: str, out: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MUJOCO_GL=backend)
    env.pop("PYOPENGL_PLATFORM", None)
    code = _SCRIPT.format(tests=str(ROOT / "tests"), out=str(out))
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120,
                          cwd=ROOT)


def _check_png(path: Path) -> None:
    import imageio.v3 as iio
    import numpy as np

    img = iio.imread(path)
    assert img.ndim == 3 and img.shape[2] in (3, 4)
    assert img.shape[0] >= 200 and img.shape[1] >= 200
    assert float(np.std(img[..., :3])) > 10  # not blank
    assert len(np.unique(img.reshape(-1, img.shape[2]), axis=0)) > 50  # a scene, not a flat fill


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_rendered_frames_are_non_blank_pngs(backend: str, tmp_path: Path) -> None:
    proc = _render(backend, tmp_path)
    if proc.returncode != 0:
        pytest.fail(f"MUJOCO_GL={backend} cannot render: {proc.stderr[-2000:]}")
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["success"], result
    pngs = sorted(tmp_path.glob("render_me_*.png"))
    assert len(pngs) >= 5  # check, take tool, place, sweep, leave, return, effect, final
    for p in (pngs[0], pngs[len(pngs) // 2], pngs[-1]):
        _check_png(p)
    gif = tmp_path / "render_me.gif"
    assert gif.exists() and gif.stat().st_size > 5_000
    import imageio.v3 as iio

    assert iio.improps(gif, index=None).shape[0] > 10  # an animation: 3 frames a second of a ~6 s run
