"""Draw one player's view cone and the objects its ``(see ...)`` reports (docs/sensors.md).

Usage: ``python scripts/draw_view_cone.py [OUT.png]`` (default ``docs/sensors_view.png``);
prints the see and sense_body messages of the drawn player.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from soccer_env.render import Renderer
from soccer_env.sensors import LANDMARK_POS, Senses
from soccer_env.simulator import Simulator

CONE = (255, 255, 160)
SEEN = (255, 230, 40)
CLOSE = (255, 120, 40)


def scene() -> tuple[Simulator, Senses, int]:
    """A 3 v 3 position; left 2 at (-10, 5) looks (normal view, neck +20) up the pitch."""
    sim = Simulator(n_left=3, n_right=3, rng=1, play_mode="play_on")
    se = Senses(sim)
    sim.trainer("(move (ball) 8 -3 0 0.8 0.3)")
    spots = {
        ("left", 1): (-48, 0, 0),
        ("left", 2): (-10, 5, -20),
        ("left", 3): (5, 12, 30),
        ("right", 1): (48, 0, 180),
        ("right", 2): (20, -8, 180),
        ("right", 3): (-12, 7, 90),
    }
    for (team, unum), (x, y, b) in spots.items():
        sim.trainer(f"(move (player {team} {unum}) {x} {y} {b} 0 0)")
    i = sim.index("left", 2)
    se.command(i, "(turn_neck 20)")
    se.step()
    return sim, se, i


def draw(out: Path) -> str:
    sim, se, i = scene()
    r = Renderer(width=1050)
    img = Image.fromarray(r.frame(sim)).convert("RGBA")
    over = Image.new("RGBA", img.size, (0, 0, 0, 0))
    d = ImageDraw.Draw(over)
    me = sim.pos[1 + i]
    head = float(sim.body_c[i] + sim.neck_c[i])
    half = float(se.visible_angle(i)) * 0.5
    reach = 130.0
    pts = [r.to_pixel(*me)] + [
        r.to_pixel(me[0] + reach * math.cos(a), me[1] + reach * math.sin(a))
        for a in np.linspace(head - half, head + half, 40)
    ]
    d.polygon(pts, fill=(*CONE, 60), outline=(*CONE, 200))
    cx, cy = r.to_pixel(*me)
    rad = 3.0 * r.scale
    d.ellipse((cx - rad, cy - rad, cx + rad, cy + rad), outline=(*CLOSE, 230), width=2)
    frame = se.visual([i])
    targets = [
        (LANDMARK_POS[j], frame.flag_seen[0, j], frame.flag_close[0, j])
        for j in range(55)
    ]
    targets.append((sim.pos[0], frame.ball_seen[0], frame.ball_close[0]))
    targets += [
        (sim.pos[1 + j], frame.pl_seen[0, j], frame.pl_close[0, j])
        for j in range(sim.n_players)
    ]
    for pos, seen, close in targets:
        if seen or close:
            colour = SEEN if seen else CLOSE
            d.line((cx, cy, *r.to_pixel(*pos)), fill=(*colour, 150), width=1)
            px, py = r.to_pixel(*pos)
            d.ellipse((px - 3, py - 3, px + 3, py + 3), fill=(*colour, 255))
    header = img.crop((0, 0, img.width, r.header_px))
    img = Image.alpha_composite(img, over).convert("RGB")
    img.paste(header.convert("RGB"), (0, 0))  # the cone stays off the status bar
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out)
    return se.see(i, frame, 0) + "\n" + se.sense_body(i)


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/sensors_view.png")
    print(draw(target))
