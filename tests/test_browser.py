"""The explorer in a real browser: ``hybridplan explore`` starts JupyterLab on a local port with a token, and
Debian's Chromium, driven headless by Playwright, works the explorer.

The test opens ``notebooks/explore.ipynb``, runs it, and then does what a user does with the first explorer
(the classic APF in the U-trap): clicks the map to move the goal, moves the ``k_rep`` slider, switches the
planner, paints an obstacle.  After each step the metrics panel must show the change and the browser console
no error; a screenshot of each step goes to ``test-output/browser/``.

Without Chromium (or Playwright) the test skips, saying so, unless ``CI`` is set: in CI a missing browser is a
failure.  Run it alone with ``pytest -m browser``.  The server is the one ``hybridplan explore`` starts (its
folder links to the repository's ``notebooks/`` and ``data/``), so the command is tested on the way.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest


ROOT = Path(__file__).resolve().parent.parent
SHOTS = ROOT / "test-output" / "browser"
# the closed network refuses Chromium's background connections; these flags keep it from trying
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run"]


def _missing(what: str):
    if os.environ.get("CI"):
        pytest.fail(f"{what}, and CI is set: the browser test must run in CI")
    pytest.skip(f"{what} (install Debian's chromium: apt-get install chromium)")


def _chromium() -> str:
    path = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
    if path is None:
        _missing("no Chromium found on PATH or at /usr/bin/chromium")
    return path


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """``hybridplan explore data/u-trap.yaml`` serving a folder that links to the repository's notebooks and data.

    Yields ``(base_url, token, folder, printed lines)``; the server stops (and the command exits 0) afterwards.
    """
    tmp = tmp_path_factory.mktemp("lab")
    root = tmp / "root"
    root.mkdir()
    for name in ("notebooks", "data"):
        (root / name).symlink_to(ROOT / name, target_is_directory=True)
    settings = tmp / "settings"
    # every cell rendered (no windowing, which empties off-screen outputs), and no news fetched
    for name, value in (("notebook-extension/tracker", {"windowingMode": "none"}),
                        ("apputils-extension/notification", {"fetchNews": "false", "checkForUpdates": False})):
        f = settings / "@jupyterlab" / f"{name}.jupyterlab-settings"
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(json.dumps(value))
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(tmp / "config"), JUPYTER_RUNTIME_DIR=str(tmp / "runtime"),
               JUPYTERLAB_SETTINGS_DIR=str(settings), JUPYTERLAB_WORKSPACES_DIR=str(tmp / "workspaces"),
               MPLBACKEND="Agg")
    proc = subprocess.Popen([sys.executable, "-m", "hybridplan.cli", "explore", str(root / "data" / "u-trap.yaml"),
                             "--dir", str(root), "--planner", "apf"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        lines = []
        for line in proc.stdout:           # the command prints the URL once the server answers
            lines.append(line.rstrip())
            if "token=" in line:
                break
        url = lines[-1].strip() if lines else ""
        assert url.startswith("http://127.0.0.1:") and "token=" in url, f"no URL from hybridplan explore: {lines}"
        yield url.split("/lab/")[0], url.split("token=")[1], root, lines
    finally:
        proc.terminate()
        try:
            code = proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise
    assert code == 0, f"hybridplan explore exited {code} on SIGTERM"


def test_hybridplan_explore_serves_its_notebook_behind_a_token(lab):
    base, token, root, lines = lab
    assert lines[-1].strip().endswith(f"/lab/tree/explore-u-trap.ipynb?token={token}"), lines
    with urllib.request.urlopen(f"{base}/api/contents/explore-u-trap.ipynb?token={token}", timeout=10) as r:
        nb = json.load(r)["content"]
    code = "".join(c["source"] for c in nb["cells"])
    assert "from hybridplan import explore" in code and "explore('data/u-trap.yaml', planner='apf')" in code
    assert (root / "explore-u-trap.ipynb").exists()
    with pytest.raises(urllib.error.HTTPError) as e:        # no token, no notebook
        urllib.request.urlopen(f"{base}/api/contents/explore-u-trap.ipynb", timeout=10)
    assert e.value.code == 403


def _map_pixels(points):
    """Where world points fall on the explorer's canvas, in CSS pixels from its top-left corner.

    The same figure and view as the notebook's explorer, drawn here with Agg, give the axes' transform.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from hybridplan import data_path, load_scene
    from hybridplan.viz.explorer import FIGSIZE
    from hybridplan.viz.mapview import MapView
    from hybridplan.viz.session import Query, replan

    fig = Figure(figsize=FIGSIZE, dpi=100)
    FigureCanvasAgg(fig)
    scene = load_scene(data_path("u-trap.yaml"))
    view = MapView(fig)
    view.show(scene, replan(scene, Query("apf")), {"dilated"})
    fig.canvas.draw()
    height = fig.bbox.height
    return [(float(px), float(height - py)) for px, py in view.ax.transData.transform(points)]


@pytest.mark.browser
def test_the_explorer_in_a_browser(lab):
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("Playwright is not installed")
    chromium = _chromium()
    base, token = lab[:2]
    SHOTS.mkdir(parents=True, exist_ok=True)
    (SHOTS / "failure.png").unlink(missing_ok=True)     # from an earlier run
    errors = []
    goal_px, paint_px = _map_pixels([(45.0, 45.0), (27.5, 35.0)])

    t0 = time.monotonic()
    marks = []

    def mark(what):
        marks.append(f"{what} {time.monotonic() - t0:.1f} s")

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, headless=True, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(f"{base}/lab/tree/notebooks/explore.ipynb?token={token}")
            page.locator(".jp-Notebook:visible").first.wait_for(timeout=30000)
            mark("opened")
            # run only once the kernel is up: requests sent while it starts are lost
            page.get_by_text("| Idle").wait_for(timeout=60000)
            page.locator(".jp-Notebook:visible").first.click()
            page.get_by_role("menuitem", name="Run", exact=True).click()
            page.get_by_role("menuitem", name="Run All Cells", exact=True).click()

            explorer = page.locator(".hp-explorer").first
            panel = explorer.locator(".hp-metrics")
            panel.wait_for(timeout=60000)
            canvas = explorer.locator(".jupyter-matplotlib-canvas-div canvas").last
            canvas.wait_for(timeout=30000)
            # the last explorer's output means every cell ran; then the page is quiet
            page.locator(".hp-explorer").nth(3).wait_for(timeout=60000)
            mark("ran")
            explorer.scroll_into_view_if_needed()
            page.wait_for_function("el => el.innerText.includes('outcome')", arg=panel.element_handle(),
                                   timeout=20000)
            assert "stalled" in panel.inner_text(), panel.inner_text()

            def step(name, action, check):
                text = panel.inner_text()
                before = _panel(text)
                action()
                # the panel changed in more than the planner's time (which differs on every run)
                page.wait_for_function(
                    "([el, old]) => { const strip = t => t.replace(/time\\s+[^\\n]*/, '');"
                    " return strip(el.innerText) !== strip(old); }",
                    arg=[panel.element_handle(), text], timeout=20000)
                time.sleep(0.5)   # a throttled replan may follow the first one
                after = _panel(panel.inner_text())
                page.screenshot(path=str(SHOTS / f"{name}.png"))
                changed = {k for k in set(before) | set(after) if k != "time" and before.get(k) != after.get(k)}
                assert changed, f"{name}: the panel did not change: {after}"
                check(before, after)
                assert not errors, f"console errors after {name}: {errors}"
                assert "internal error" not in str(after), after
                mark(name)

            def click_map(px):
                box = canvas.bounding_box()
                page.mouse.click(box["x"] + px[0], box["y"] + px[1])

            def goal_moved(before, after):   # above the U the classic field gets there
                x, y = (float(v) for v in after["goal"].strip("()").split(","))
                assert abs(x - 45) < 0.5 and abs(y - 45) < 0.5, after["goal"]
                assert before["outcome"].startswith("stalled") and after["outcome"] == "reached", after

            step("1-goal", lambda: click_map(goal_px), goal_moved)

            def slide():
                slider = explorer.locator(".widget-slider", has_text="k_rep")
                slider.locator(".noUi-handle").click()
                for _ in range(3):
                    page.keyboard.press("ArrowRight")

            def replanned(before, after):   # same query, a stronger repulsion: the path keeps farther off
                assert after["goal"] == before["goal"] and after["outcome"] == "reached", after
                assert float(after["clearance"].split()[0]) > float(before["clearance"].split()[0]), (before, after)

            step("2-k_rep", slide, replanned)

            def hybrid(before, after):
                assert after["planner"].startswith("iapf-ia*"), after
                assert "APF steps + IA*" in after["effort"], after

            step("3-planner", lambda: explorer.locator(".widget-dropdown", has_text="planner").locator("select")
                 .select_option("iapf-ia*"), hybrid)

            def paint():
                explorer.locator(".widget-toggle-buttons button", has_text="paint").click()
                click_map(paint_px)

            def painted(before, after):
                assert before["map"].endswith("(0 painted, 0 erased)"), before
                assert not after["map"].endswith("(0 painted, 0 erased)"), after
                assert int(after["map"].split()[0]) > int(before["map"].split()[0]), after

            step("4-paint", paint, painted)
        except Exception:
            page.screenshot(path=str(SHOTS / "failure.png"))
            raise
        finally:
            browser.close()
            print("; ".join(marks))


def _panel(text: str) -> dict:
    """The metrics panel's text as label -> value (its first line under "planner")."""
    lines = [ln for ln in text.splitlines() if ln.strip()]
    out = {"planner": lines[0] if lines else ""}
    for ln in lines[1:]:
        k, _, v = ln.partition("\t")
        out[k.strip()] = v.strip()
    return out
