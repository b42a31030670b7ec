"""slipkit animate: each model to a small GIF (quick settings), decodable, more than one frame; bad input named."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from slipkit.animate import MODELS, animate, scene
from slipkit.cli import main
from slipkit.errors import ParameterError

QUICK = dict(fps=5, dpi=25, frames_per_jump=5)


@pytest.mark.parametrize("model", MODELS)
def test_each_model_animates_to_a_gif(model, tmp_path):
    r = animate(model, tmp_path / f"{model}.gif", jumps=1 if model == "scm" else 2, **QUICK)
    assert r.stopped is None and r.jumps == (1 if model == "scm" else 2)
    with Image.open(r.path) as im:
        assert im.format == "GIF" and im.n_frames == r.frames > 1
        im.seek(im.n_frames - 1)
        im.load()


def test_scene_follows_the_trajectory_api():
    from slipkit.scm import ScmExactMap, ScmParams

    sc = scene("scm", start=0.55, control=math.radians(30), frames_per_jump=10)
    st = ScmExactMap(ScmParams()).step(0.55, math.radians(30))
    assert sc.data["y"][0] == pytest.approx(0.55) and sc.data["y"][-1] == pytest.approx(st.apex, rel=1e-9)
    assert sc.data["theta"].min() == pytest.approx(math.radians(30))  # the crank reaches θ2 in stance
    sc = scene("aslip", control=(math.radians(103), 0.02, -0.01), jumps=1, frames_per_jump=10)
    assert sc.data["phase"].tolist().count(1) > 0 and sc.data["force"].max() > 0


def test_fixed_control_stops_at_the_first_failed_jump():
    from slipkit.status import StepStatus

    # a fixed control that keeps adding energy: the run ends on a failed jump, the jumps before it are shown
    sc = scene("aslip", start=(0.0, 1.4, 2.0), control=(math.radians(103), 0.05, 0.05), jumps=50, frames_per_jump=4)
    assert 1 <= sc.jumps < 50 and isinstance(sc.stopped, StepStatus) and sc.stopped is not StepStatus.OK
    # a first jump that fails is bad input: the message names the start and the control
    with pytest.raises(ParameterError, match=r"start = .*control = .*first jump fails \(NEGATIVE_FORWARD_SPEED"):
        scene("aslip", start=(0.0, 1.4, 2.0), control=(math.radians(110), 0.02, -0.01), jumps=2)


@pytest.mark.parametrize(
    "kw, name",
    [
        (dict(model="walker"), "model"),
        (dict(model="scm", jumps=0), "jumps"),
        (dict(model="scm", jumps=51), "jumps"),
        (dict(model="aslip", start=(1.4, 2.0)), "start"),
        (dict(model="hopper", control=(1.7, 0.0)), "control"),
        (dict(model="terrain", control=(1.8, 0.0, 0.0)), "control"),
        (dict(model="scm", fps=0), "fps"),
        (dict(model="scm", dpi=5), "dpi"),
        (dict(model="scm", frames_per_jump=2), "frames_per_jump"),
        (dict(model="scm", start=0.1), "start"),
    ],
)
def test_bad_input_names_the_parameter(kw, name, tmp_path):
    with pytest.raises(ParameterError, match=name):
        animate(out=tmp_path / "a.gif", **kw)
    assert not (tmp_path / "a.gif").exists()


def test_bad_file_name(tmp_path, monkeypatch):
    with pytest.raises(ParameterError, match=r"out = .*\.png.*\.gif or \.mp4"):
        animate("scm", tmp_path / "a.png")
    import shutil

    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(ParameterError, match="ffmpeg"):
        animate("scm", tmp_path / "a.mp4")


def test_cli_animate(tmp_path, capsys):
    out = tmp_path / "s.gif"
    assert (
        main(
            [
                "animate",
                "scm",
                "--out",
                str(out),
                "--control",
                "30",
                "--fps",
                "5",
                "--dpi",
                "25",
                "--frames-per-jump",
                "5",
            ]
        )
        == 0
    )
    assert "5 frames, 1 jump(s)" in capsys.readouterr().out and out.exists()
    assert main(["animate", "walker", "--out", str(out)]) == 2
    assert "model = 'walker'" in capsys.readouterr().err
    assert main(["animate", "aslip", "--out", str(tmp_path / "a.gif"), "--control", "103", "0.02"]) == 2
    assert "control" in capsys.readouterr().err


def test_cli_reports_degrees_and_checks_the_planning_box(tmp_path, capsys):
    out = str(tmp_path / "a.gif")
    assert main(["animate", "scm", "--out", out, "--control", "90"]) == 2
    err = capsys.readouterr().err
    assert "θ2) = 90°" in err and "[15°, 45°]" in err and "rad" not in err, err
    # 1.8 given in degrees (radians by mistake): refused up front, naming the range, before any jump runs
    assert main(["animate", "aslip", "--out", out, "--control", "1.8", "0", "0"]) == 2
    err = capsys.readouterr().err
    assert "θ_TD) = 1.8°" in err and "[90°, 135°]" in err, err
    assert main(["animate", "hopper", "--out", out, "--control", "130", "0", "0"]) == 2
    assert "[90°, 125°]" in capsys.readouterr().err
    assert main(["animate", "aslip", "--out", out, "--control", "100", "0.2", "0"]) == 2
    assert "control[1] (ℓ_c1) = 0.2 m is outside [-0.05, 0.05] m" in capsys.readouterr().err
    # a first jump that fails: the control is shown in degrees too
    assert main(["animate", "aslip", "--out", out, "--control", "110", "0.02", "-0.01", "--jumps", "2"]) == 2
    err = capsys.readouterr().err
    assert "control = (110°, 0.02 m, -0.01 m): the first jump fails" in err, err
    assert not (tmp_path / "a.gif").exists()


def test_library_controls_are_radians_and_checked_against_the_box(tmp_path):
    with pytest.raises(
        ParameterError,
        match=r"control\[0\] \(θ2\) = 1.5708 rad is outside \[0.261799, 0.785398\] "
        r"rad \(\[15°, 45°\]\)",
    ):
        animate("scm", tmp_path / "a.gif", control=math.radians(90))
    with pytest.raises(ParameterError, match=r"θ_TD\) = 0.5° is outside \[90°, 135°\]"):
        scene("aslip", control=(0.5, 0.0, 0.0), degrees=True)
    sc = scene("aslip", control=(103.0, 0.02, -0.01), jumps=1, frames_per_jump=4, degrees=True)
    ref = scene("aslip", control=(math.radians(103.0), 0.02, -0.01), jumps=1, frames_per_jump=4)
    assert np.array_equal(sc.data["y"], ref.data["y"])


def test_seed_only_where_it_is_used(tmp_path, capsys):
    for model in ("scm", "aslip", "hopper"):
        with pytest.raises(ParameterError, match=f"seed = 3: only the terrain animation is seeded.*'{model}'"):
            scene(model, seed=3)
    assert main(["animate", "scm", "--out", str(tmp_path / "a.gif"), "--seed", "0"]) == 2
    assert "seed" in capsys.readouterr().err
    a = scene("terrain", seed=3, jumps=1, frames_per_jump=4)
    b = scene("terrain", seed=4, jumps=1, frames_per_jump=4)
    assert not np.array_equal(a.info["terrain"].heights, b.info["terrain"].heights)


def test_out_folder_must_exist(tmp_path, capsys):
    out = tmp_path / "no" / "such" / "a.gif"
    with pytest.raises(ParameterError, match=r"folder .*such' does not exist; create it first"):
        animate("scm", out)
    assert main(["animate", "scm", "--out", str(out)]) == 2
    assert "does not exist" in capsys.readouterr().err and not (tmp_path / "no").exists()
    (tmp_path / "f").write_text("")
    with pytest.raises(ParameterError, match="is not a folder"):
        animate("scm", tmp_path / "f" / "a.gif")


def test_default_frames_are_320_by_240(tmp_path):
    r = animate("scm", tmp_path / "a.gif", frames_per_jump=4)
    with Image.open(r.path) as im:
        assert im.size == (320, 240)
