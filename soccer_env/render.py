"""Top-down pictures of a match: RGB frames, a live window and video files.

Three pieces, each importing its optional dependency only when it is used (install them
with ``pip install "soccer-env[render]"``):

* :class:`Renderer` draws one frame of a :class:`~soccer_env.simulator.Simulator` with
  Pillow and returns it as an ``(H, W, 3)`` ``uint8`` RGB array; it needs no display.
  A frame shows the grass, the pitch lines, both goals, every player (a disc in its
  team colour, its uniform number, a tick for its body direction), the ball, and a
  status bar with the score, the play mode and the clock.
* :class:`HumanWindow` shows frames in a pygame window (``render_mode="human"``).
* :func:`write_video` writes frames to a ``.gif`` (Pillow) or an ``.mp4`` (imageio with
  imageio-ffmpeg).

Frames are drawn in the server's global frame: +x towards the right goal, +y down the
screen, so the left team attacks to the right. The pitch, the players and the ball are
drawn at ``supersample`` times the size and downsampled (antialiasing; the pitch is drawn
once and cached); the status bar is drawn afterwards at the final size so that its text
stays crisp. Players and the ball are drawn larger than life (``PLAYER_DRAW_RADIUS_M``,
``BALL_DRAW_RADIUS_M``) to be seen; uniform numbers are left out when the discs are
smaller than ``MIN_NUMBER_RADIUS_PX`` (at the default margin, widths under about 500 px).

Usage::

    from soccer_env.render import Renderer, write_video

    renderer = Renderer(width=840)
    frames = []
    for _ in range(100):
        sim.step()
        frames.append(renderer.frame(sim, score=(0, 0)))
    write_video(frames, "match.mp4", fps=10)
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

from soccer_env.params import (
    CENTER_CIRCLE_R,
    CORNER_ARC_R,
    CYCLE_SECONDS,
    GOAL_AREA_LENGTH,
    GOAL_AREA_WIDTH,
    GOAL_DEPTH,
    GOAL_POST_RADIUS,
    PENALTY_AREA_LENGTH,
    PENALTY_AREA_WIDTH,
    PENALTY_SPOT_DIST,
    PITCH_LENGTH,
    PITCH_WIDTH,
)

if TYPE_CHECKING:  # pragma: no cover
    from PIL import ImageDraw

    from soccer_env.simulator import Simulator

__all__ = [
    "HumanWindow",
    "RenderDependencyError",
    "Renderer",
    "format_clock",
    "write_video",
]

RGB = tuple[int, int, int]

# --- colours (RGB) -----------------------------------------------------------------------
GRASS_COLOURS: tuple[RGB, RGB] = ((62, 142, 60), (56, 131, 54))  # alternating stripes
MARGIN_COLOUR: RGB = (47, 112, 46)  # the grass outside the touch and goal lines
LINE_COLOUR: RGB = (240, 240, 240)
GOAL_NET_COLOUR: RGB = (185, 195, 185)
GOAL_OUTLINE_COLOUR: RGB = (235, 235, 235)
POST_COLOUR: RGB = (255, 255, 255)
LEFT_COLOUR: RGB = (245, 210, 35)  # yellow
LEFT_GOALIE_COLOUR: RGB = (150, 225, 75)  # yellow-green
RIGHT_COLOUR: RGB = (220, 50, 60)  # red
RIGHT_GOALIE_COLOUR: RGB = (235, 120, 185)  # pink
#: the field players' colours in words (left, right), as the CLI names the teams
TEAM_COLOUR_NAMES: tuple[str, str] = ("yellow", "red")
PLAYER_OUTLINE_COLOUR: RGB = (20, 20, 20)
DIRECTION_COLOUR: RGB = (20, 20, 20)
DARK_TEXT_COLOUR: RGB = (15, 15, 15)
LIGHT_TEXT_COLOUR: RGB = (255, 255, 255)
BALL_COLOUR: RGB = (255, 255, 255)
BALL_OUTLINE_COLOUR: RGB = (25, 25, 25)
HEADER_COLOUR: RGB = (28, 30, 36)
HEADER_TEXT_COLOUR: RGB = (235, 235, 235)
HEADER_DIM_TEXT_COLOUR: RGB = (160, 165, 175)

# --- sizes ---------------------------------------------------------------------------------
LINE_WIDTH_M = 0.15  # pitch line width (a real pitch has 12 cm lines)
MIN_LINE_WIDTH_PX = 1.0  # ... but never thinner than this in the final image
GRASS_STRIPES = 18  # mowing stripes across the pitch length (0: plain grass)
SPOT_RADIUS_M = 0.3  # centre and penalty spots
POST_DRAW_RADIUS_M = max(GOAL_POST_RADIUS, 0.3)  # posts, enlarged to be seen
PLAYER_DRAW_RADIUS_M = 1.4  # players are drawn at max(player_size, this)
MIN_PLAYER_RADIUS_PX = 3.0
PLAYER_OUTLINE_M = 0.12
DIRECTION_TICK = (0.8, 1.75)  # body-direction tick: from/to, in player radii
DIRECTION_WIDTH_M = 0.28
BALL_DRAW_RADIUS_M = 0.6  # the ball (0.085 m) is drawn at max(ball_size, this)
MIN_BALL_RADIUS_PX = 2.0
BALL_OUTLINE_M = 0.12
NUMBER_FONT_RADII = 1.1  # uniform-number font size, in player radii
MIN_NUMBER_RADIUS_PX = 6.0  # numbers are left out on discs smaller than this
HEADER_HEIGHT_FRACTION = 0.045  # status bar height, as a fraction of the width
MIN_HEADER_PX = 16
SUPERSAMPLE = 2  # shapes are drawn at this multiple of the size, then downsampled
CYCLES_PER_SECOND = round(1.0 / CYCLE_SECONDS)  # 10

_INSTALL_HINT = 'pip install "soccer-env[render]"  (or: pip install {pkg})'


class RenderDependencyError(DependencyNotInstalled, ImportError):
    """An optional rendering dependency (Pillow, pygame-ce, imageio) is missing."""


def _require(module: str, pkg: str, what: str) -> Any:
    """Import ``module`` or raise :class:`RenderDependencyError` naming the extra."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise RenderDependencyError(
            f"{what} needs the '{pkg}' package, which is not installed; "
            + _INSTALL_HINT.format(pkg=pkg)
        ) from e


def _pil() -> tuple[Any, Any, Any]:
    _require("PIL", "pillow", "Rendering")
    from PIL import Image, ImageDraw, ImageFont

    return Image, ImageDraw, ImageFont


def _luminance(c: RGB) -> float:
    return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]


def _text_colour_on(c: RGB) -> RGB:
    return DARK_TEXT_COLOUR if _luminance(c) > 140 else LIGHT_TEXT_COLOUR


def format_clock(time: int) -> str:
    """The server clock as ``mm:ss`` (10 cycles per second), e.g. ``3000 → "05:00"``."""
    seconds = max(int(time), 0) // CYCLES_PER_SECOND
    minutes, seconds = divmod(seconds, 60)
    return f"{minutes:02d}:{seconds:02d}"


class Renderer:
    """Draws frames of a :class:`~soccer_env.simulator.Simulator` with Pillow.

    The image is a status bar on top of the pitch and ``margin_m`` metres of grass
    around it. The pitch keeps its aspect ratio; if ``height`` is given and does not
    match it, the pitch is centred in the space left.

    Args:
        width: image width in pixels.
        height: image height in pixels; ``None`` derives it from the pitch aspect, the
            margin and the status bar.
        margin_m: grass shown around the touch and goal lines, metres (must be at
            least the goal depth to show the goals whole).
        supersample: shapes are drawn at this multiple of the size and downsampled
            (1 turns antialiasing off).

    Raises:
        ValueError: for a width or height too small to draw, or a negative margin.
        RenderDependencyError: if Pillow is not installed (raised by :meth:`frame`).
    """

    def __init__(
        self,
        width: int = 840,
        height: int | None = None,
        margin_m: float = 5.0,
        *,
        supersample: int = SUPERSAMPLE,
    ) -> None:
        if not isinstance(width, (int, np.integer)) or width < 64:
            raise ValueError(f"width must be an integer >= 64, got {width!r}")
        if not math.isfinite(margin_m) or margin_m < 0:
            raise ValueError(f"margin_m must be a finite number >= 0, got {margin_m!r}")
        if not isinstance(supersample, (int, np.integer)) or not 1 <= supersample <= 4:
            raise ValueError(
                f"supersample must be an integer in 1..4, got {supersample!r}"
            )
        self.width = int(width)
        self.margin_m = float(margin_m)
        self.supersample = int(supersample)
        self.header_px = max(MIN_HEADER_PX, round(self.width * HEADER_HEIGHT_FRACTION))
        view_w = PITCH_LENGTH + 2.0 * self.margin_m  # metres shown across
        view_h = PITCH_WIDTH + 2.0 * self.margin_m
        if height is None:
            scale = self.width / view_w
            height = self.header_px + round(view_h * scale)
        if not isinstance(height, (int, np.integer)) or height < self.header_px + 32:
            raise ValueError(
                f"height must be an integer >= {self.header_px + 32} "
                f"(the status bar takes {self.header_px} px), got {height!r}"
            )
        self.height = int(height)
        field_h = self.height - self.header_px
        #: pixels per metre in the final image
        self.scale = min(self.width / view_w, field_h / view_h)
        # pixel position of the world origin (the centre spot) in the final image
        self._cx = self.width / 2.0
        self._cy = self.header_px + field_h / 2.0
        self._background: Any = None  # cached pitch, supersampled
        self._background_key: tuple[float, ...] | None = None
        self._fonts: dict[int, Any] = {}

    # ------------------------------------------------------------------------------------
    # geometry
    @property
    def shape(self) -> tuple[int, int, int]:
        """Shape of the frames: ``(height, width, 3)``."""
        return (self.height, self.width, 3)

    def to_pixel(self, x: float, y: float) -> tuple[float, float]:
        """Pixel coordinates (column, row) in the final image of the world point (x, y).

        Pixel centres are at half-integers: the pixel holding the point is
        ``(int(col), int(row))``.
        """
        return (self._cx + x * self.scale, self._cy + y * self.scale)

    def _px(self, x: float, y: float) -> tuple[float, float]:
        """World → pixel coordinates on the supersampled canvas."""
        s = self.supersample
        return ((self._cx + x * self.scale) * s, (self._cy + y * self.scale) * s)

    def _len(self, metres: float, min_px: float = 0.0) -> float:
        """A length in metres → pixels on the supersampled canvas (at least ``min_px``
        final-image pixels)."""
        return max(metres * self.scale, min_px) * self.supersample

    # ------------------------------------------------------------------------------------
    # drawing helpers (world coordinates)
    def _polyline(
        self,
        d: ImageDraw.ImageDraw,
        pts: Sequence[tuple[float, float]],
        width: float,
        colour: RGB,
    ) -> None:
        w = max(1, round(width))
        xy = [self._px(x, y) for x, y in pts]
        d.line(xy, fill=colour, width=w, joint="curve")
        # round the free ends too, so that thick lines meet cleanly
        r = w / 2.0
        if w > 2:
            for px, py in (xy[0], xy[-1]):
                d.ellipse((px - r, py - r, px + r, py + r), fill=colour)

    def _arc(
        self,
        d: ImageDraw.ImageDraw,
        cx: float,
        cy: float,
        r: float,
        a0: float,
        a1: float,
        width: float,
        colour: RGB,
    ) -> None:
        """An arc of radius r (metres) around (cx, cy) from angle a0 to a1 (degrees,
        clockwise on screen, as atan2(y, x) in the server frame)."""
        n = max(8, int(abs(a1 - a0) / 3))
        angles = np.radians(np.linspace(a0, a1, n + 1))
        pts = [(cx + r * math.cos(a), cy + r * math.sin(a)) for a in angles]
        self._polyline(d, pts, width, colour)

    def _disc(
        self,
        d: ImageDraw.ImageDraw,
        x: float,
        y: float,
        r_px: float,
        fill: RGB,
        outline: RGB | None = None,
        outline_px: float = 0.0,
    ) -> None:
        px, py = self._px(x, y)
        if outline is not None and outline_px > 0:
            d.ellipse((px - r_px, py - r_px, px + r_px, py + r_px), fill=outline)
            r_px = max(r_px - outline_px, 0.5)
        d.ellipse((px - r_px, py - r_px, px + r_px, py + r_px), fill=fill)

    def _font(self, size: int) -> Any:
        size = max(int(size), 6)
        font = self._fonts.get(size)
        if font is None:
            _, _, ImageFont = _pil()
            try:
                font = ImageFont.load_default(size=size)
            except (TypeError, OSError, ImportError):  # old Pillow or no FreeType
                font = ImageFont.load_default()
            self._fonts[size] = font
        return font

    @staticmethod
    def _text(
        d: ImageDraw.ImageDraw,
        xy: tuple[float, float],
        text: str,
        font: Any,
        fill: RGB,
        align: str = "centre",
        caps: bool = False,
    ) -> float:
        """Draw text vertically centred on xy[1] (its ink, or with ``caps`` the height of
        a capital); horizontally centred on, left of (align="right") or right of
        (align="left") xy[0]. Returns the text width."""
        left, top, right, bottom = d.textbbox((0, 0), text, font=font)
        w = right - left
        if align == "centre":
            x = xy[0] - (left + right) / 2.0
        elif align == "left":
            x = xy[0] - left
        else:
            x = xy[0] - right
        if caps:  # centre the capital height, so that descenders hang below
            _, top, _, bottom = d.textbbox((0, 0), "H", font=font)
        y = xy[1] - (top + bottom) / 2.0
        d.text((round(x), round(y)), text, font=font, fill=fill)
        return float(w)

    # ------------------------------------------------------------------------------------
    # the static pitch
    def _draw_pitch(self, goal_width: float) -> Any:
        Image, ImageDraw, _ = _pil()
        s = self.supersample
        img = Image.new("RGB", (self.width * s, self.height * s), MARGIN_COLOUR)
        d = ImageDraw.Draw(img)
        hl, hw = PITCH_LENGTH / 2.0, PITCH_WIDTH / 2.0
        # grass, in mowing stripes
        n = max(GRASS_STRIPES, 1)
        for k in range(n):
            x0 = -hl + PITCH_LENGTH * k / n
            x1 = -hl + PITCH_LENGTH * (k + 1) / n
            (p0x, p0y), (p1x, p1y) = self._px(x0, -hw), self._px(x1, hw)
            d.rectangle(
                (round(p0x), round(p0y), round(p1x), round(p1y)),
                fill=GRASS_COLOURS[k % 2 if GRASS_STRIPES else 0],
            )
        lw = self._len(LINE_WIDTH_M, MIN_LINE_WIDTH_PX)
        line = LINE_COLOUR
        # goals: the net behind each goal line, then the posts (after the lines)
        gy = goal_width / 2.0
        for sx in (-1.0, 1.0):
            gx0, gx1 = sx * hl, sx * (hl + GOAL_DEPTH)
            (a, b), (c, e) = self._px(min(gx0, gx1), -gy), self._px(max(gx0, gx1), gy)
            d.rectangle((a, b, c, e), fill=GOAL_NET_COLOUR)
            self._polyline(
                d,
                [(gx0, -gy), (gx1, -gy), (gx1, gy), (gx0, gy)],
                lw,
                GOAL_OUTLINE_COLOUR,
            )
        # touch and goal lines
        self._polyline(
            d, [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw), (-hl, -hw)], lw, line
        )
        # halfway line, centre circle and spot
        self._polyline(d, [(0.0, -hw), (0.0, hw)], lw, line)
        self._arc(d, 0.0, 0.0, CENTER_CIRCLE_R, 0.0, 360.0, lw, line)
        spot = self._len(SPOT_RADIUS_M, 1.5)
        self._disc(d, 0.0, 0.0, spot, line)
        # penalty and goal areas, penalty spots and arcs
        pa_x, pa_y = hl - PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH / 2.0
        ga_x, ga_y = hl - GOAL_AREA_LENGTH, GOAL_AREA_WIDTH / 2.0
        spot_x = hl - PENALTY_SPOT_DIST
        # half-angle of the part of the penalty arc outside the penalty area
        ratio = min(max((spot_x - pa_x) / CENTER_CIRCLE_R, -1.0), 1.0)
        arc_half = math.degrees(math.acos(ratio))
        for sx in (-1.0, 1.0):
            self._polyline(
                d,
                [
                    (sx * hl, -pa_y),
                    (sx * pa_x, -pa_y),
                    (sx * pa_x, pa_y),
                    (sx * hl, pa_y),
                ],
                lw,
                line,
            )
            self._polyline(
                d,
                [
                    (sx * hl, -ga_y),
                    (sx * ga_x, -ga_y),
                    (sx * ga_x, ga_y),
                    (sx * hl, ga_y),
                ],
                lw,
                line,
            )
            self._disc(d, sx * spot_x, 0.0, spot, line)
            towards = 0.0 if sx < 0 else 180.0  # the arc bulges towards the centre
            self._arc(
                d,
                sx * spot_x,
                0.0,
                CENTER_CIRCLE_R,
                towards - arc_half,
                towards + arc_half,
                lw,
                line,
            )
        # corner arcs (the quarter inside the pitch)
        for cx, cy, a0 in (
            (-hl, -hw, 0.0),
            (hl, -hw, 90.0),
            (hl, hw, 180.0),
            (-hl, hw, 270.0),
        ):
            self._arc(d, cx, cy, CORNER_ARC_R, a0, a0 + 90.0, lw, line)
        # goal posts
        post = self._len(POST_DRAW_RADIUS_M, 1.5)
        for sx in (-1.0, 1.0):
            for sy in (-1.0, 1.0):
                self._disc(
                    d,
                    sx * (hl - GOAL_POST_RADIUS),
                    sy * (gy + GOAL_POST_RADIUS),
                    post,
                    POST_COLOUR,
                    PLAYER_OUTLINE_COLOUR,
                    self._len(0.06, 0.5),
                )
        return img

    def _pitch(self, goal_width: float) -> Any:
        key = (float(goal_width),)
        if self._background is None or self._background_key != key:
            self._background = self._draw_pitch(goal_width)
            self._background_key = key
        return self._background.copy()

    # ------------------------------------------------------------------------------------
    # a frame
    @staticmethod
    def team_colour(side: int, goalie: bool = False) -> RGB:
        """The disc colour of a player of ``side`` (+1 left, −1 right)."""
        if side > 0:
            return LEFT_GOALIE_COLOUR if goalie else LEFT_COLOUR
        return RIGHT_GOALIE_COLOUR if goalie else RIGHT_COLOUR

    def player_radius_px(self, size: float) -> float:
        """Drawn radius, in final-image pixels, of a player of radius ``size`` metres."""
        return max(max(size, PLAYER_DRAW_RADIUS_M) * self.scale, MIN_PLAYER_RADIUS_PX)

    def ball_radius_px(self, size: float) -> float:
        """Drawn radius, in final-image pixels, of a ball of radius ``size`` metres."""
        return max(max(size, BALL_DRAW_RADIUS_M) * self.scale, MIN_BALL_RADIUS_PX)

    def frame(
        self,
        sim: Simulator,
        *,
        score: tuple[int, int] = (0, 0),
        team_names: tuple[str, str] = ("left", "right"),
    ) -> np.ndarray:
        """Draw the current state of ``sim``.

        Args:
            sim: the simulator (reads ``pos``, ``body``, ``side``, ``unum``, ``goalie``,
                ``psize``, ``params``, ``play_mode`` and ``time``).
            score: goals of the left and the right team.
            team_names: names shown in the status bar, left team first.

        Returns:
            An ``(height, width, 3)`` ``uint8`` RGB image.

        Raises:
            RenderDependencyError: if Pillow is not installed.
        """
        _, ImageDraw, _ = _pil()
        s = self.supersample
        img = self._pitch(float(sim.params.goal_width))
        d = ImageDraw.Draw(img)
        pos = np.asarray(sim.pos, dtype=float)
        n = len(sim.side)
        body = np.asarray(sim.body, dtype=float)
        psize = np.asarray(getattr(sim, "psize", np.full(n, sim.params.player_size)))
        goalie = np.asarray(getattr(sim, "goalie", np.zeros(n, dtype=bool)))
        # players: disc, outline, body-direction tick
        labels: list[tuple[float, float, str, RGB, float]] = []
        outline = self._len(PLAYER_OUTLINE_M, 1.0)
        tick_w = max(1, round(self._len(DIRECTION_WIDTH_M, 1.0)))
        for i in range(n):
            x, y = pos[1 + i]
            if not (math.isfinite(x) and math.isfinite(y)):
                continue
            colour = self.team_colour(int(sim.side[i]), bool(goalie[i]))
            r = self.player_radius_px(float(psize[i]))
            self._disc(d, x, y, r * s, colour, PLAYER_OUTLINE_COLOUR, outline)
            a = float(body[i])
            if math.isfinite(a):
                px, py = self._px(x, y)
                c, sn = math.cos(a) * r * s, math.sin(a) * r * s
                r0, r1 = DIRECTION_TICK
                d.line(
                    (px + r0 * c, py + r0 * sn, px + r1 * c, py + r1 * sn),
                    fill=DIRECTION_COLOUR,
                    width=tick_w,
                )
            labels.append((x, y, str(int(sim.unum[i])), _text_colour_on(colour), r))
        # uniform numbers
        for x, y, label, colour, r in labels:
            if r >= MIN_NUMBER_RADIUS_PX:
                font = self._font(round(NUMBER_FONT_RADII * r * s))
                self._text(d, self._px(x, y), label, font, colour)
        # the ball, on top
        bx, by = pos[0]
        if math.isfinite(bx) and math.isfinite(by):
            rb = self.ball_radius_px(float(sim.params.ball_size)) * s
            ol = self._len(BALL_OUTLINE_M, 1.0)
            self._disc(d, bx, by, rb, BALL_COLOUR, BALL_OUTLINE_COLOUR, ol)
        if s > 1:
            img = img.reduce(s)
        d = ImageDraw.Draw(img)
        self._draw_header(d, sim, score, team_names)
        return np.asarray(img, dtype=np.uint8).copy()

    def _draw_header(
        self,
        d: ImageDraw.ImageDraw,
        sim: Simulator,
        score: tuple[int, int],
        team_names: tuple[str, str],
    ) -> None:
        h, w = self.header_px, self.width
        d.rectangle((0, 0, w - 1, h - 1), fill=HEADER_COLOUR)
        font = self._font(round(h * 0.55))
        small = self._font(round(h * 0.45))
        cy = h / 2.0
        pad = max(4.0, h * 0.3)
        gap, sq = h * 0.5, h * 0.45
        # centre: [swatch] left  2 - 1  right [swatch]
        text = self._text
        sw = text(
            d,
            (w / 2, cy),
            f"{int(score[0])} - {int(score[1])}",
            font,
            HEADER_TEXT_COLOUR,
            caps=True,
        )
        x = w / 2 - sw / 2 - gap
        x -= text(d, (x, cy), str(team_names[0]), font, LEFT_COLOUR, "right", True)
        x -= gap * 0.6
        d.rectangle((x - sq, cy - sq / 2, x, cy + sq / 2), fill=LEFT_COLOUR)
        x = w / 2 + sw / 2 + gap
        x += text(d, (x, cy), str(team_names[1]), font, RIGHT_COLOUR, "left", True)
        x += gap * 0.6
        d.rectangle((x, cy - sq / 2, x + sq, cy + sq / 2), fill=RIGHT_COLOUR)
        # left: the play mode; right: the clock and the cycle
        mode = str(sim.play_mode)
        text(d, (pad, cy), mode, small, HEADER_DIM_TEXT_COLOUR, "left", True)
        t = int(sim.time)
        clock = f"{format_clock(t)}  [{t}]"
        text(d, (w - pad, cy), clock, small, HEADER_TEXT_COLOUR, "right", True)


class HumanWindow:
    """A pygame window that shows frames (``render_mode="human"``).

    The window opens at the first :meth:`show` with the frame's size (and resizes if the
    frame size changes). Closing it by the window manager sets :attr:`is_open` to False;
    later :meth:`show` calls are ignored.

    Args:
        title: the window caption.

    Raises:
        RenderDependencyError: if pygame (``pygame-ce``) is not installed.
    """

    def __init__(self, title: str = "soccer_env") -> None:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        self._pg = _require("pygame", "pygame-ce", "The human render window")
        self.title = title
        self._screen: Any = None
        self._clock: Any = None
        self._closed = False

    @property
    def is_open(self) -> bool:
        """Whether the window is (or can still be) shown."""
        return not self._closed

    def show(self, frame: np.ndarray, fps: int = 10) -> None:
        """Show one ``(H, W, 3)`` uint8 RGB frame and wait to keep ``fps`` frames a second.

        Args:
            frame: the image, as returned by :meth:`Renderer.frame`.
            fps: frames per second to pace to (0 or less: do not wait).

        Raises:
            ValueError: if the frame is not an ``(H, W, 3)`` array.
        """
        if self._closed:
            return
        pg = self._pg
        frame = np.ascontiguousarray(frame, dtype=np.uint8)
        if frame.ndim != 3 or frame.shape[2] != 3:
            raise ValueError(f"frame must have shape (H, W, 3), got {frame.shape}")
        h, w = frame.shape[:2]
        if self._screen is None or self._screen.get_size() != (w, h):
            pg.display.init()
            pg.display.set_caption(self.title)
            self._screen = pg.display.set_mode((w, h))
            self._clock = pg.time.Clock()
        surface = pg.image.frombuffer(frame.tobytes(), (w, h), "RGB")
        self._screen.blit(surface, (0, 0))
        for event in pg.event.get():
            if event.type == pg.QUIT:
                self.close()
                return
        pg.display.flip()
        if fps and fps > 0:
            self._clock.tick(fps)

    def close(self) -> None:
        """Close the window (safe to call more than once)."""
        if self._screen is not None:
            self._pg.display.quit()
            self._pg.quit()
            self._screen = None
        self._closed = True

    def __enter__(self) -> HumanWindow:  # noqa: PYI034
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _check_frame(frame: np.ndarray, shape: tuple[int, ...] | None) -> np.ndarray:
    a = np.asarray(frame)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"frames must have shape (H, W, 3), got {a.shape}")
    if shape is not None and a.shape != shape:
        raise ValueError(f"all frames must have the same shape: {a.shape} != {shape}")
    if a.dtype != np.uint8:
        a = np.clip(a, 0, 255).astype(np.uint8)
    return a


class VideoWriter:
    """Write RGB frames to a video file one at a time (a context manager).

    ``.gif`` is written with Pillow when the writer closes (consecutive identical frames
    are merged into one longer frame, as Pillow does; a GIF keeps its frames in memory
    as palette images); ``.mp4`` is streamed with imageio and imageio-ffmpeg (H.264,
    yuv420p; an odd width or height is padded by one pixel, which the codec needs), so a
    long match needs no more memory than one frame.

    Raises:
        ValueError: for a suffix other than ``.gif``/``.mp4``, frames of the wrong or of
            differing shapes, ``fps <= 0``, or closing with no frame written.
        RenderDependencyError: if the writer's package is not installed.
    """

    def __init__(self, path: str | Path, fps: int = 10) -> None:
        self.path = Path(path)
        self.suffix = self.path.suffix.lower()
        if self.suffix not in (".gif", ".mp4"):
            raise ValueError(
                f"unsupported video format {self.path.suffix!r}: use .gif or .mp4"
            )
        if not fps or fps <= 0:
            raise ValueError(f"fps must be > 0, got {fps!r}")
        self.fps = fps
        self.count = 0
        self._shape: tuple[int, ...] | None = None
        self._images: list[Any] = []
        self._writer: Any = None
        if self.suffix == ".gif":
            self._image_cls = _pil()[0]
        else:
            _require("imageio_ffmpeg", "imageio-ffmpeg", "Writing .mp4 videos")
            _require("imageio", "imageio", "Writing .mp4 videos")

    def append(self, frame: np.ndarray) -> None:
        """Add one (H, W, 3) uint8 RGB frame."""
        a = _check_frame(frame, self._shape)
        self._shape = a.shape
        self.count += 1
        if self.suffix == ".gif":
            self._images.append(self._image_cls.fromarray(a).quantize(colors=255))
            return
        h, w = a.shape[:2]
        if h % 2 or w % 2:
            a = np.pad(a, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
        if self._writer is None:
            import imageio.v2 as iio

            self._writer = iio.get_writer(
                self.path,
                format="FFMPEG",
                mode="I",
                fps=self.fps,
                codec="libx264",
                pixelformat="yuv420p",
                macro_block_size=1,
            )
        self._writer.append_data(a)

    def close(self) -> Path:
        """Finish the file; returns its path."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        elif self._images:
            first, rest = self._images[0], self._images[1:]
            first.save(
                self.path,
                save_all=True,
                append_images=rest,
                duration=round(1000 / self.fps),
                loop=0,
            )
            self._images = []
        elif self.count == 0:
            raise ValueError("no frames to write")
        return self.path

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is None:
            self.close()
        elif self._writer is not None:
            self._writer.close()
            self._writer = None


def write_video(frames: Iterable[np.ndarray], path: str | Path, fps: int = 10) -> Path:
    """Write RGB frames to a video file (see :class:`VideoWriter`).

    Args:
        frames: ``(H, W, 3)`` uint8 RGB images, all of one shape.
        path: the file to write; its suffix picks the format.
        fps: frames per second.

    Returns:
        The path written.
    """
    with VideoWriter(path, fps) as writer:
        for frame in frames:
            writer.append(frame)
    return writer.path
