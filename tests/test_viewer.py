"""The browser viewer: the page's data, and the page itself in a real headless chromium.

The browser tests run where chromium, its driver and selenium are installed (Debian:
``apt-get install -y chromium chromium-driver``; ``pip install selenium`` or the
``browser`` extra) and are skipped elsewhere. ``.ci/run`` installs them.
"""

from __future__ import annotations

import base64
import io
import json
import re
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from soccer_env.replay import ReplayLog
from soccer_env.viewer import overlay_entry, write_html

from .conftest import REFERENCE

GAME = REFERENCE / "game.rcg.gz"


def _data(html: str) -> dict:
    m = re.search(
        r'<script id="match-data" type="application/json">(.*?)</script>', html, re.S
    )
    assert m is not None
    return json.loads(m.group(1))


def test_page_carries_the_match(tmp_path):
    log = ReplayLog(GAME)
    out = write_html(tmp_path / "g.html", log)
    html = out.read_text()
    assert (
        "http://" not in html and "https://" not in html and "<script src" not in html
    )
    d = _data(html)
    assert d["teams"] == ["TL", "TR"] and len(d["frames"]) == 77
    assert d["slots"] == [
        ["l", 1, True],
        ["l", 2, False],
        ["l", 3, False],
        ["r", 1, True],
        ["r", 2, False],
    ]
    last = d["frames"][-1]
    assert last["t"] == 67 and d["modes"][last["m"]] == "goal_l" and last["s"] == [1, 0]
    assert last["b"] == [52.96, -2.29] and last["p"][2] == [38.65, -4.53, 4.7]
    assert d["overlay"] is None


def test_script_end_tag_in_a_name_cannot_break_the_page(tmp_path):
    log = ReplayLog(GAME)
    html = write_html(tmp_path / "g.html", log, title="</script><b>x").read_text()
    assert html.count("</script>") == 2
    assert _data(html)["title"] == "</script><b>x"


def test_overlay_weights_are_quantised_against_the_largest():
    grids: dict = {}
    w = np.array([[0.5, -1.0], [0.25, 0.0]])
    e = overlay_entry(
        grids,
        task="GotoBall",
        weights=w,
        dirs=np.array([0.0, np.pi / 2]),
        values=np.array([0.0, 1.0]),
        kind="velocity",
        cell=(0, 0),
    )
    q = np.frombuffer(base64.b64decode(e["w"]), dtype=np.int8).reshape(2, 2)
    assert q.tolist() == [[64, -127], [32, 0]]
    assert grids["velocity2x2"]["dirs"] == [0.0, 90.0] and e["cell"] == [0, 0]
    with pytest.raises(ValueError, match="does not fit its grid"):
        overlay_entry(
            grids,
            task="x",
            weights=w,
            dirs=np.zeros(3),
            values=np.zeros(2),
            kind="velocity",
        )


# ----------------------------------------------------------------------------- the browser
def _browser_ready() -> str:
    if shutil.which("chromium") is None and shutil.which("chromium-browser") is None:
        return "chromium is not installed (apt-get install -y chromium chromium-driver)"
    if shutil.which("chromedriver") is None:
        return "chromedriver is not installed (apt-get install -y chromium-driver)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install selenium)"
    return ""


browser = pytest.mark.skipif(bool(_browser_ready()), reason=_browser_ready() or "ready")


@pytest.fixture(scope="module")
def driver():
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    opts = Options()
    for arg in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--window-size=1200,1000",
    ):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)
    yield d
    d.quit()


def _open(driver, path: Path) -> list:
    driver.get(path.resolve().as_uri())
    time.sleep(0.3)
    return [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]


def _pixel(driver, x: float, y: float) -> list[int]:
    return driver.execute_script(
        "const [u, v] = window.viewer.toCanvas(arguments[0], arguments[1]);"
        "return Array.from(document.getElementById('pitch').getContext('2d')"
        ".getImageData(Math.round(u), Math.round(v), 1, 1).data);",
        x,
        y,
    )


@browser
def test_page_loads_plays_and_scrubs(driver, tmp_path):
    log = ReplayLog(GAME)
    page = write_html(tmp_path / "game.html", log)
    assert _open(driver, page) == []
    assert driver.execute_script("return window.viewer.n") == 77
    clock = driver.find_element("id", "clock")
    before = clock.text
    assert before.startswith("1 ")
    driver.find_element("id", "play").click()
    time.sleep(1.2)
    frame = driver.execute_script("return window.viewer.frame")
    assert frame >= 5, frame  # 10 cycles a second at 1x
    assert clock.text != before
    driver.find_element("id", "play").click()  # pause
    # scrub: the range input, as a user drags it, to show l 3's shot (show 49)
    k = next(i for i, f in enumerate(log.frames) if f.time == 49)
    driver.execute_script(
        "const s = document.getElementById('scrub'); s.value = arguments[0];"
        "s.dispatchEvent(new Event('input'));",
        k,
    )
    shown = driver.execute_script("return window.viewer.shown()")
    f = log.frames[k]
    assert shown["t"] == 49 and clock.text.startswith("49 ")
    assert shown["ball"] == [round(f.ball[0], 2), round(f.ball[1], 2)]
    l3 = f.players[("l", 3)]
    assert shown["players"][2][:2] == [round(l3.pos[0], 2), round(l3.pos[1], 2)]
    assert (
        min(_pixel(driver, f.ball[0], f.ball[1])[:3]) > 230
    )  # the ball is drawn there
    yellow = [(245, 210, 35)]
    ring = [
        _pixel(driver, l3.pos[0] + 0.9 * np.cos(a), l3.pos[1] + 0.9 * np.sin(a))[:3]
        for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)
    ]
    assert any(
        max(abs(c - y) for c, y in zip(px, yellow[0], strict=True)) < 12 for px in ring
    ), ring
    assert _open(driver, page) == []  # and nothing went wrong on the way


@browser
def test_screenshot_is_a_match(driver, tmp_path):
    from PIL import Image

    page = write_html(tmp_path / "game.html", ReplayLog(GAME))
    assert _open(driver, page) == []
    driver.execute_script("window.viewer.seek(40)")
    img = np.asarray(
        Image.open(io.BytesIO(driver.get_screenshot_as_png())).convert("RGB")
    )
    colours = len(np.unique(img.reshape(-1, 3), axis=0))
    green = np.mean((img[..., 1] > img[..., 0] + 30) & (img[..., 1] > img[..., 2] + 30))
    assert colours > 200 and green > 0.3, (colours, green)


@browser
def test_rollout_page_shows_the_action_map(driver, tmp_path):
    from agents.cli import rollout_main

    page = tmp_path / "r.html"
    assert (
        rollout_main(
            ["--cycles", "30", "--html", str(page), "--overlay", "left_2", "--quiet"]
        )
        == 0
    )
    d = _data(page.read_text())
    assert d["overlay"]["agent"] == "left_2" and len(d["overlay"]["frames"]) == 31
    assert _open(driver, page) == []
    driver.execute_script("window.viewer.seek(10)")
    entry = d["overlay"]["frames"][10]
    info = driver.find_element("id", "overlay-info").text
    assert info.startswith(f"left_2: task {entry['task']}")
    driver.find_element("id", "overlay").click()  # off
    assert driver.find_element("id", "overlay-info").text == ""
