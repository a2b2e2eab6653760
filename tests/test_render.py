"""Tests of soccer_env.render: frames, the pygame window and video files."""

from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pytest

pytest.importorskip("PIL")

from gymnasium.error import DependencyNotInstalled

from soccer_env import ServerParams, Simulator
from soccer_env import render
from soccer_env.params import PITCH_LENGTH, PITCH_WIDTH

HAVE_FFMPEG = (
    importlib.util.find_spec("imageio") is not None
    and importlib.util.find_spec("imageio_ffmpeg") is not None
)


def make_sim(n_left: int = 3, n_right: int = 3, **kw) -> Simulator:
    sim = Simulator(
        ServerParams(), n_left=n_left, n_right=n_right, rng=0, play_mode="play_on"
    )
    for k, v in kw.items():
        setattr(sim, k, v)
    return sim


def placed_sim() -> Simulator:
    """3 v 3 with every player and the ball well apart; left face +x, right face -x."""
    sim = make_sim()
    spots = [
        (-40.0, -20.0),
        (-20.0, 10.0),
        (-5.0, -25.0),
        (40.0, 20.0),
        (20.0, -10.0),
        (5.0, 25.0),
    ]
    for i, p in enumerate(spots):
        sim.pos[1 + i] = p
    sim.body[:3] = 0.0
    sim.body[3:] = math.pi
    sim.pos[0] = (10.0, 5.0)
    return sim


def pixel(
    img: np.ndarray, renderer: render.Renderer, x: float, y: float, dy_px: float = 0.0
) -> np.ndarray:
    col, row = renderer.to_pixel(x, y)
    return img[int(row + dy_px), int(col)].astype(int)


def close_to(a: np.ndarray, colour: tuple[int, int, int], tol: int = 40) -> bool:
    return bool(np.all(np.abs(np.asarray(a, dtype=int) - np.asarray(colour)) <= tol))


# --- frames ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("width", "height", "margin"),
    [
        (840, None, 5.0),
        (400, None, 5.0),
        (640, 480, 5.0),
        (1200, 500, 3.0),
        (300, 300, 0.0),
    ],
)
def test_frame_shape_and_dtype(width, height, margin):
    r = render.Renderer(width, height, margin_m=margin)
    img = r.frame(placed_sim())
    assert img.dtype == np.uint8
    assert img.shape == r.shape
    assert img.shape[1] == width and img.shape[2] == 3
    if height is not None:
        assert img.shape[0] == height
    assert img.flags.writeable and img.flags.c_contiguous


def test_derived_height_follows_pitch_aspect():
    r = render.Renderer(840, margin_m=5.0)
    field_h = r.height - r.header_px
    assert field_h == round(840 * (PITCH_WIDTH + 10.0) / (PITCH_LENGTH + 10.0))
    assert render.Renderer(840, margin_m=0.0).height < r.height


def test_to_pixel_keeps_pitch_inside_image():
    for r in (
        render.Renderer(840),
        render.Renderer(640, 640),
        render.Renderer(1000, 300),
    ):
        for sx in (-1, 1):
            for sy in (-1, 1):
                col, row = r.to_pixel(sx * PITCH_LENGTH / 2, sy * PITCH_WIDTH / 2)
                assert 0 <= col <= r.width and r.header_px <= row <= r.height
        # +x to the right, +y down the screen
        assert r.to_pixel(1, 0)[0] > r.to_pixel(0, 0)[0]
        assert r.to_pixel(0, 1)[1] > r.to_pixel(0, 0)[1]


def test_player_pixels_have_team_colour_and_ball_is_white():
    r = render.Renderer(840)
    sim = placed_sim()
    img = r.frame(sim)
    rad = r.player_radius_px(float(sim.psize[0]))
    for i in range(sim.n_players):
        x, y = sim.pos[1 + i]
        expected = r.team_colour(int(sim.side[i]), bool(sim.goalie[i]))
        # below the centre: inside the disc, clear of the number and the direction tick
        assert close_to(pixel(img, r, x, y, 0.6 * rad), expected), (i, expected)
        # most of the disc has the colour
        col, row = r.to_pixel(x, y)
        k = int(rad * 0.7)
        patch = img[int(row) - k : int(row) + k + 1, int(col) - k : int(col) + k + 1]
        share = np.mean(np.all(np.abs(patch.astype(int) - expected) <= 40, axis=-1))
        assert share > 0.4, (i, share)
    ball = pixel(img, r, *sim.pos[0])
    assert np.all(ball >= 220), ball
    # far from everything: grass
    grass = pixel(img, r, -30.0, 25.0)
    assert any(close_to(grass, g, 10) for g in render.GRASS_COLOURS)


def test_team_and_goalie_colours_differ():
    colours = {
        render.Renderer.team_colour(1),
        render.Renderer.team_colour(-1),
        render.Renderer.team_colour(1, True),
        render.Renderer.team_colour(-1, True),
    }
    assert len(colours) == 4
    r = render.Renderer(840)
    sim = placed_sim()
    img = r.frame(sim)
    rad = r.player_radius_px(0.3)
    left = pixel(img, r, *sim.pos[2], 0.6 * rad)  # left field player (unum 2)
    right = pixel(img, r, *sim.pos[5], 0.6 * rad)  # right field player (unum 2)
    assert np.abs(left - right).sum() > 150
    goalie = pixel(img, r, *sim.pos[1], 0.6 * rad)  # left goalie
    assert sim.goalie[0] and np.abs(goalie - left).sum() > 60


def test_body_direction_tick_is_drawn_in_front():
    r = render.Renderer(840)
    sim = placed_sim()
    rad = r.player_radius_px(0.3)
    x, y = sim.pos[2]
    sim.body[1] = 0.0  # facing +x
    img = r.frame(sim)
    front = r.to_pixel(x, y)
    tip = img[int(front[1]), int(front[0] + 1.4 * rad)].astype(int)
    back = img[int(front[1]), int(front[0] - 1.4 * rad)].astype(int)
    assert tip.sum() < 150  # the dark tick
    assert back.sum() > 150  # grass behind
    sim.body[1] = math.pi / 2  # facing +y (down the screen)
    img = r.frame(sim)
    assert img[int(front[1] + 1.4 * rad), int(front[0])].astype(int).sum() < 150


def test_pitch_markings():
    r = render.Renderer(1680)
    sim = make_sim(0, 0)
    sim.pos[0] = (0.0, -60.0)  # ball off the picture
    img = r.frame(sim)
    white = (240, 240, 240)
    for x, y in [
        (0.0, 0.0),
        (-41.5, 0.0),
        (41.5, 0.0),
        (0.0, 20.0),
        (-52.5, 30.0),
        (52.5, -30.0),
        (0.0, 9.15),
        (-36.0, 15.0),
        (47.0, 5.0),
        (20.0, -34.0),
    ]:
        assert close_to(pixel(img, r, x, y), white, 50), (x, y, pixel(img, r, x, y))
    # the goal net behind the goal line, grass beside it
    assert close_to(pixel(img, r, -53.7, 0.0), render.GOAL_NET_COLOUR, 20)
    assert close_to(pixel(img, r, 53.7, 0.0), render.GOAL_NET_COLOUR, 20)
    assert close_to(pixel(img, r, 53.7, 12.0), render.MARGIN_COLOUR, 10)


def test_header_shows_score_mode_and_clock():
    r = render.Renderer(840)
    sim = placed_sim()
    sim.time = 3000
    a = r.frame(sim, score=(0, 0))
    b = r.frame(sim, score=(3, 2), team_names=("HELIOS", "Cyrus"))
    sim.play_mode = "corner_kick_l"
    c = r.frame(sim, score=(3, 2), team_names=("HELIOS", "Cyrus"))
    sim.time = 3001
    d = r.frame(sim, score=(3, 2), team_names=("HELIOS", "Cyrus"))
    h = r.header_px
    header = a[:h]
    assert close_to(header[1, 1], render.HEADER_COLOUR, 5)
    assert len(np.unique(header.reshape(-1, 3), axis=0)) > 10  # text is drawn
    for x, y in ((a, b), (b, c), (c, d)):
        assert not np.array_equal(x[:h], y[:h])
        assert np.array_equal(x[h:], y[h:])  # the pitch is unchanged


@pytest.mark.parametrize(
    "mode", ["before_kick_off", "goal_l", "penalty_setup_r", "time_over"]
)
def test_frames_in_other_play_modes(mode):
    sim = make_sim(11, 11)
    sim.play_mode = mode
    img = render.Renderer(640).frame(
        sim, score=(10, 12), team_names=("a" * 30, "b" * 30)
    )
    assert img.shape == render.Renderer(640).shape


def test_full_teams_and_odd_states_render():
    sim = make_sim(11, 11)
    rng = np.random.default_rng(0)
    # some players off the picture
    sim.pos[1:] = rng.uniform((-60, -45), (60, 45), size=(22, 2))
    sim.body[:] = rng.uniform(-np.pi, np.pi, 22)
    sim.pos[3] = (np.nan, 0.0)
    sim.pos[0] = (0.0, 0.0)
    sim.pos[1] = (0.3, 0.2)  # overlaps the ball: the ball stays on top
    r = render.Renderer(840)
    img = r.frame(sim)
    assert np.all(pixel(img, r, 0.0, 0.0) >= 220)


def test_clock_format():
    assert render.format_clock(0) == "00:00"
    assert render.format_clock(9) == "00:00"
    assert render.format_clock(10) == "00:01"
    assert render.format_clock(3000) == "05:00"
    assert render.format_clock(6599) == "10:59"


def test_renderer_arguments_are_checked():
    with pytest.raises(ValueError, match="width"):
        render.Renderer(10)
    with pytest.raises(ValueError, match="height"):
        render.Renderer(840, 20)
    with pytest.raises(ValueError, match="margin_m"):
        render.Renderer(840, margin_m=-1.0)


def test_missing_pillow_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "PIL", None)
    with pytest.raises(
        render.RenderDependencyError, match=r"soccer-env\[render\]"
    ) as e:
        render.Renderer(320).frame(placed_sim())
    assert isinstance(e.value, ImportError)
    assert isinstance(e.value, DependencyNotInstalled)
    assert "pillow" in str(e.value)


def test_missing_pygame_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)
    with pytest.raises(ImportError, match="pygame-ce"):
        render.HumanWindow()


# --- videos ---------------------------------------------------------------------------------
def moving_frames(renderer: render.Renderer, n: int) -> list[np.ndarray]:
    sim = placed_sim()
    frames = []
    for k in range(n):
        sim.pos[0] = (-30.0 + 6.0 * k, 0.0)
        sim.time = k
        frames.append(renderer.frame(sim))
    return frames


def test_write_gif(tmp_path):
    from PIL import Image

    r = render.Renderer(320)
    frames = moving_frames(r, 5)
    out = render.write_video(iter(frames), tmp_path / "clip.gif", fps=5)
    assert out == tmp_path / "clip.gif" and out.stat().st_size > 0
    with Image.open(out) as im:
        assert im.n_frames == 5
        assert im.size == (r.width, r.height)
        assert im.info["duration"] == 200
        im.seek(2)
        assert np.abs(np.asarray(im.convert("RGB"), dtype=int) - frames[2]).mean() < 8


@pytest.mark.skipif(not HAVE_FFMPEG, reason="imageio / imageio-ffmpeg not installed")
@pytest.mark.parametrize("size", [(320, None), (201, 151)])
def test_write_mp4(tmp_path, size):
    import subprocess

    import imageio_ffmpeg

    r = render.Renderer(*size)
    frames = moving_frames(r, 6)
    out = render.write_video(frames, str(tmp_path / "clip.mp4"), fps=10)
    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(out)]
    cmd += ["-f", "rawvideo", "-pix_fmt", "rgb24", "-"]
    raw = subprocess.run(cmd, capture_output=True, check=True).stdout
    h, w = r.height + r.height % 2, r.width + r.width % 2  # padded to even sizes
    got = np.frombuffer(raw, np.uint8).reshape(-1, h, w, 3)
    assert len(got) == 6
    assert np.abs(got[3][: r.height, : r.width].astype(int) - frames[3]).mean() < 12


def test_write_video_rejects_bad_input(tmp_path):
    frame = np.zeros((10, 10, 3), np.uint8)
    with pytest.raises(ValueError, match="unsupported video format"):
        render.write_video([frame], tmp_path / "clip.avi")
    with pytest.raises(ValueError, match="no frames"):
        render.write_video([], tmp_path / "clip.gif")
    with pytest.raises(ValueError, match="shape"):
        render.write_video([np.zeros((10, 10)), frame], tmp_path / "clip.gif")
    with pytest.raises(ValueError, match="same shape"):
        render.write_video(
            [frame, np.zeros((12, 10, 3), np.uint8)], tmp_path / "clip.gif"
        )
    with pytest.raises(ValueError, match="fps"):
        render.write_video([frame], tmp_path / "clip.gif", fps=0)


# --- the window -----------------------------------------------------------------------------
def test_human_window_dummy_driver(monkeypatch):
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    import pygame

    r = render.Renderer(320)
    frames = moving_frames(r, 3)
    win = render.HumanWindow("test")
    try:
        for f in frames:
            win.show(f, fps=0)
        assert win.is_open
        shown = pygame.surfarray.array3d(pygame.display.get_surface()).swapaxes(0, 1)
        assert np.array_equal(shown, frames[-1])
        win.show(
            render.Renderer(200).frame(placed_sim()), fps=100
        )  # a new size resizes
        assert pygame.display.get_surface().get_size() == (
            200,
            render.Renderer(200).height,
        )
        with pytest.raises(ValueError, match="shape"):
            win.show(np.zeros((5, 5), np.uint8))
    finally:
        win.close()
    assert not win.is_open
    win.close()  # idempotent
    win.show(frames[0])  # ignored once closed
