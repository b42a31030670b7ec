"""slipkit animate: each model to a small GIF (quick settings), decodable, more than one frame; bad input named."""
from __future__ import annotations

import math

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
    assert sc.data["theta"].min() == pytest.approx(math.radians(30))      # the crank reaches θ2 in stance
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


@pytest.mark.parametrize("kw, name", [
    (dict(model="walker"), "model"), (dict(model="scm", jumps=0), "jumps"), (dict(model="scm", jumps=51), "jumps"),
    (dict(model="aslip", start=(1.4, 2.0)), "start"), (dict(model="hopper", control=(1.7, 0.0)), "control"),
    (dict(model="terrain", control=(1.8, 0.0, 0.0)), "control"), (dict(model="scm", fps=0), "fps"),
    (dict(model="scm", dpi=5), "dpi"), (dict(model="scm", frames_per_jump=2), "frames_per_jump"),
    (dict(model="scm", start=0.1), "start"),
])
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
    assert main(["animate", "scm", "--out", str(out), "--control", "30", "--fps", "5", "--dpi", "25",
                 "--frames-per-jump", "5"]) == 0
    assert "5 frames, 1 jump(s)" in capsys.readouterr().out and out.exists()
    assert main(["animate", "walker", "--out", str(out)]) == 2
    assert "model = 'walker'" in capsys.readouterr().err
    assert main(["animate", "aslip", "--out", str(tmp_path / "a.gif"), "--control", "103", "0.02"]) == 2
    assert "control" in capsys.readouterr().err
