"""The command line."""


import numpy as np
import pytest

import xjoint
from xjoint.cli import main


def test_presets_command(capsys):
    assert main(["presets"]) == 0
    assert capsys.readouterr().out.split() == xjoint.presets()


def test_info_shows_the_routing_table(capsys):
    assert main(["info", "3x-fully-actuated"]) == 0
    out = capsys.readouterr().out
    assert "3 joints, 4 cables" in out
    assert "diagonal-right (d)" in out and "left (a)" in out and "right (b)" in out and "left (c)" in out
    assert "k_left" in out and "600.0" in out


def test_draw_writes_a_picture(tmp_path):
    out = tmp_path / "robot.png"
    assert main(["draw", "3j3c-prototype", "--alpha-deg", "20,10,-30", "-o", str(out)]) == 0
    assert out.stat().st_size > 10_000


def test_bad_arguments_are_reported(capsys, tmp_path):
    assert main(["draw", "3j3c-prototype", "--alpha-deg", "20,10", "-o", str(tmp_path / "x.png")]) == 2
    assert "the robot has 3 joints, got 2 angles" in capsys.readouterr().err
    assert main(["info", "no-such-robot"]) == 2
    assert "neither a preset" in capsys.readouterr().err


def test_info_reads_a_file(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    path.write_text(xjoint.preset_toml("2j2c"))
    assert main(["info", str(path)]) == 0
    assert "2j2c" in capsys.readouterr().out


def test_stability_command(tmp_path, capsys):
    assert main(["stability", "2j2c", "--controller", "task-ctc", "--outputs", "x", "--grid", "91", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "% of 91 feasible points unstable" in out
    assert (tmp_path / "2j2c-task-ctc-x.npz").exists() and (tmp_path / "2j2c-task-ctc-x.png").exists()


def test_stability_command_two_axes_and_cobot(tmp_path, capsys):
    assert main(["stability", "3j3c-degenerate", "--grid", "21", "--quiet", "-o", str(tmp_path)]) == 0
    assert "PCTC on q = xy" in capsys.readouterr().out
    data = np.load(tmp_path / "3j3c-degenerate-pctc-xy.npz")
    assert data["max_real"].shape == (21, 21) and data["alpha"].shape == (21, 21, 3)
    assert (tmp_path / "3j3c-degenerate-pctc-xy.png").exists()
    assert main(["stability", "4j3c-force", "--controller", "cobot", "--grid", "9", "--quiet", "-o", str(tmp_path)]) == 0
    assert (tmp_path / "4j3c-force-cobot-xy.npz").exists()


def test_summary_names_the_joints_and_cables(capsys):
    robot = xjoint.Robot.preset("3x-fully-actuated")
    text = robot.summary()
    assert text.startswith("3x-fully-actuated: ") and "3 joints, 4 cables" in text
    assert main(["info", "3x-fully-actuated"]) == 0
    assert capsys.readouterr().out == text + "\n"  # xjoint info prints Robot.summary()


def test_scenario_and_identification_errors_are_xjoint_errors(tmp_path, capsys):
    from xjoint import ident, scenario

    assert issubclass(scenario.ScenarioError, xjoint.XjointError)
    assert issubclass(ident.IdentificationError, xjoint.XjointError)
    assert issubclass(xjoint.XjointError, ValueError)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,theta0\n0,x\n")
    assert main(["identify", "3x-fully-actuated", str(bad)]) == 2  # named, no traceback
    assert capsys.readouterr().err.startswith("xjoint: error: ")


def test_workspace_command_writes_the_map_and_its_figure(tmp_path, capsys):
    """xjoint workspace: the tension-feasible workspace of an underactuated robot, the
    wrench-feasible one of the fully actuated 3-X robot, and a bad force box named."""
    assert main(["workspace", "3j3c-prototype", "--grid", "9", "--f-max", "60", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "tension-feasible workspace on" in out and "cm^2" in out
    assert (tmp_path / "3j3c-prototype-tension-feasible.npz").exists()
    assert (tmp_path / "3j3c-prototype-tension-feasible.png").exists()
    assert main(["workspace", "3x-fully-actuated", "--grid", "5", "--f-min", "2", "--f-max", "60", "--force-box", "2,2",
                 "-o", str(tmp_path)]) == 0
    assert "wrench-feasible workspace on" in capsys.readouterr().out
    assert main(["workspace", "3x-fully-actuated", "--force-box", "2", "-o", str(tmp_path)]) == 2
    assert "--force-box" in capsys.readouterr().err


def test_bad_command_line_input_is_one_line_and_a_non_zero_exit(tmp_path, capsys):
    """What used to end in a traceback, or write files from a bad grid."""
    assert main(["equilibrium", "2j2c", "--x", "0.1", "--f-ext", "a,b"]) == 2
    assert "--f-ext: expected numbers separated by commas" in capsys.readouterr().err
    assert main(["draw", "2j2c", "--alpha-deg", "10,10", "-o", str(tmp_path / "robot.unknownext")]) == 2
    assert "cannot write a picture as '.unknownext'" in capsys.readouterr().err
    assert not (tmp_path / "robot.unknownext").exists()
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"\xff\xfe")
    assert main(["info", str(bad)]) == 2
    assert "not UTF-8 text" in capsys.readouterr().err
    with pytest.raises(SystemExit) as grid:
        main(["stability", "2j2c", "--outputs", "x", "--grid", "1", "-o", str(tmp_path / "st")])
    assert grid.value.code == 2 and "expected 2 to 100001 points" in capsys.readouterr().err
    assert not (tmp_path / "st").exists()


def test_report_writes_only_the_chosen_section(tmp_path, capsys):
    from xjoint.report import SECTIONS

    assert main(["report", "--section", "presets", "-o", str(tmp_path)]) == 0
    index = (tmp_path / "index.html").read_text()
    assert all(f"id='{name}'" in index for name in xjoint.presets())
    assert "id='statics'" not in index and "id='simulation'" not in index and "sections presets" in index
    assert main(["report", "--section", "figures", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown report section(s) ['figures']" in err and "statics, stability" in err
    with pytest.raises(SystemExit):
        main(["report", "--help"])
    usage = " ".join(capsys.readouterr().out.split())
    assert all(name in usage for name in SECTIONS)
