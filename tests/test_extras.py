"""A missing optional dependency is a one-line message naming the extra that brings it."""

from __future__ import annotations

import sys

import pytest

from bentknee_gym import cli
from bentknee_gym._extras import MissingExtra, require


def test_require_names_the_extra():
    with pytest.raises(MissingExtra, match=r"^writing MP4 needs imageio-ffmpeg: pip install "
                                           r"'bentknee-gym\[video\]'$"):
        require("imageio_ffmpeg.no_such_module", "video", "writing MP4")
    assert require("math", "video", "x").pi > 3


def test_cli_figures_without_matplotlib(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # an import of it now fails
    monkeypatch.delitem(sys.modules, "bentknee_gym.figures", raising=False)
    status = cli.main(["figures", "--out", str(tmp_path), "--quick", "--only", "fig5"])
    err = capsys.readouterr().err.strip()
    assert status == 1
    assert err == ("bentknee: bentknee figures needs matplotlib: pip install "
                   "'bentknee-gym[figures]'")


def test_rendering_without_pygame(monkeypatch):
    import gymnasium as gym

    import bentknee_gym  # noqa: F401

    monkeypatch.setitem(sys.modules, "pygame", None)
    env = gym.make("BentKneeWalkerContinuous-v0", render_mode="rgb_array")
    env.reset(seed=0)
    with pytest.raises(MissingExtra, match=r"rendering needs pygame: .*bentknee-gym\[render\]"):
        env.render()
    env.close()
