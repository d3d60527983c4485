"""Test-session settings: MuJoCo's offscreen OpenGL platform is chosen when mujoco is first
imported, so it is set before any test module imports it (EGL: no display needed)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

# wheel/smoke.py is a script test_wheel.py runs in a fresh environment, not a test module
# (--doctest-modules would import it here)
collect_ignore = ["wheel/smoke.py"]
