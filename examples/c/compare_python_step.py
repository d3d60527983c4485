"""Every controller through the C ABI against the Python API's ``step``, on 1000 random inputs.

Loads ``target/release/libxjoint_c.so`` with ctypes, configures each controller from the
same settings twice (a ``[controller]`` table for the C ABI, the keywords of the Python
class), steps both on the same 1000 random measurements, references and desired forces,
and checks that the tensions and the internal states are equal bit for bit (and that an
input one refuses the other refuses too).

    python examples/c/compare_python_step.py [target/release/libxjoint_c.so]
"""

import ctypes as C
import os
import sys

import numpy as np

import xjoint

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
P = C.POINTER(C.c_double)
S = C.c_size_t


def load(path: str) -> C.CDLL:
    lib = C.CDLL(path)
    lib.xj_robot_from_preset.argtypes = [C.c_char_p, C.POINTER(C.c_void_p)]
    lib.xj_controller_from_toml.argtypes = [C.c_void_p, C.c_char_p, C.POINTER(C.c_void_p)]
    lib.xj_controller_step.argtypes = [C.c_void_p, P, S, P, S, P, S, P, P, P, S, P, S, C.c_double, P, S]
    lib.xj_controller_get_state.argtypes = [C.c_void_p, P, S]
    lib.xj_controller_free.argtypes = [C.c_void_p]
    lib.xj_robot_free.argtypes = [C.c_void_p]
    lib.xj_last_error.argtypes = [C.c_char_p, S]
    return lib


def ptr(a: np.ndarray | None) -> "C._Pointer[C.c_double] | None":
    return None if a is None else a.ctypes.data_as(P)


def toml(settings: dict) -> bytes:
    def value(v: object) -> str:
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(float(v))
    return "\n".join(f"{k} = {value(v)}" for k, v in settings.items()).encode()


def compare(lib: C.CDLL, preset: str, cls: type, settings: dict, f_desired: float | None) -> int:
    robot = xjoint.Robot.preset(preset)
    n, nc = robot.n_joints, robot.n_cables
    kw = dict(settings)
    if f_desired is not None:
        kw["f_desired"] = f_desired
    py = cls(robot, **kw)
    table = {"kind": cls._kind, **settings} | ({"f_desired": [f_desired]} if f_desired is not None else {})
    r, c = C.c_void_p(), C.c_void_p()
    assert lib.xj_robot_from_preset(preset.encode(), C.byref(r)) == 0
    if lib.xj_controller_from_toml(r, toml(table), C.byref(c)) != 0:
        msg = C.create_string_buffer(512)
        lib.xj_last_error(msg, 512)
        raise SystemExit(f"{cls.__name__}: {msg.value.decode()}")
    joint_space = cls is xjoint.JointCtc
    m = n if joint_space else len(py.outputs)
    rng = np.random.default_rng(19)
    base = 0.15 * np.sin(np.arange(1, n + 1))
    ee = robot.end_effector(base)
    failures = stepped = 0
    out = np.zeros(nc)
    for k in range(1000):
        alpha = base + rng.uniform(-0.05, 0.05, n)
        alpha_dot = rng.uniform(-0.5, 0.5, n)
        f_ext = np.array([rng.uniform(-1.0, 4.0), rng.uniform(-1.0, 1.0)])
        q = (base + rng.uniform(-0.02, 0.02, n)) if joint_space else np.array(ee[:m]) + rng.uniform(-0.01, 0.01, m)
        q_dot, q_ddot = rng.uniform(-0.1, 0.1, m), rng.uniform(-0.5, 0.5, m)
        force = None
        if f_desired is not None and k % 2 == 0:  # every other step an explicit desired force
            force = np.array([f_desired + rng.uniform(-1.0, 1.0)])
        ref = {"q": q, "q_dot": q_dot, "q_ddot": q_ddot} | ({"force": force} if force is not None else {})
        try:
            f_py = py.step(alpha, alpha_dot, ref, f_ext=f_ext, dt=1e-3)
        except xjoint.XjointError:
            f_py = None
        s = lib.xj_controller_step(c, ptr(alpha), n, ptr(alpha_dot), n, ptr(f_ext), 2, ptr(q), ptr(q_dot), ptr(q_ddot), m,
                                   ptr(force), 0 if force is None else 1, 1e-3, ptr(out), nc)
        if f_py is None:
            failures += s == 0
            continue
        stepped += 1
        state = np.zeros(py.state.size)
        lib.xj_controller_get_state(c, ptr(state), state.size)
        if s != 0 or not np.array_equal(out, f_py) or not np.array_equal(state, py.state):
            failures += 1
    lib.xj_controller_free(c)
    lib.xj_robot_free(r)
    print(f"{cls.__name__} on {preset}: {stepped} steps compared, {failures} differ")
    return 1 if failures or stepped < 900 else 0


def main() -> int:
    lib = load(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "libxjoint_c.so"))
    cases = [
        ("4j3c-force", xjoint.TaskCtc, {"f_max": 200.0}, None),
        ("4j3c-force", xjoint.Pctc, {"omega": 12.0}, None),
        ("4j3c-force", xjoint.Phfmc, {"force_outputs": "x", "f_max": 200.0}, 3.0),
        ("4j3c-force", xjoint.Admittance, {"k_d": 100.0}, None),
        ("4j3c-force", xjoint.ContactSupervisor, {"kp_force": 0.1, "ki_force": 10.0}, 3.0),
        ("3x-fully-actuated", xjoint.JointCtc, {}, None),
        ("6j4c", xjoint.Pctc, {"outputs": "xyg"}, None),
    ]
    failed = sum(compare(lib, *case) for case in cases)
    print(f"compare_python_step: {len(cases) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
