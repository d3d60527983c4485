"""Test-session settings: MuJoCo's offscreen OpenGL platform is chosen when mujoco is first
imported, so it is set before any test module imports it (EGL: no display needed)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

# wheel/smoke.py is a script test_wheel.py runs in a fresh environment, not a test module
# (--doctest-modules would import it here)
collect_ignore = ["wheel/smoke.py"]


def pytest_collection_modifyitems(config, items):
    """The longest tests (the whole report, the wheel in a fresh environment) first: pytest-xdist
    (`make test` runs two workers) then starts them at once while the other worker takes the
    rest, instead of leaving one of them for last. A stable sort: every other test keeps its order."""
    items.sort(key=lambda item: 0 if item.get_closest_marker("slow") or item.get_closest_marker("wheel") else 1)
