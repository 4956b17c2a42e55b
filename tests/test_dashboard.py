"""The dashboard in a real headless browser (Debian's chromium, driven by Playwright)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import httpx
import pytest
from conftest import API_TOKEN, finish, post, wait_until

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
FIGURES_LOADED = "[...document.querySelectorAll('#plots img')].every(i => i.complete && i.naturalWidth > 0)"
RENDER_TIMEOUT_S = 60
"""A figure or map is drawn on request (matplotlib, cv2): on a loaded 2-core machine that takes more than httpx's
default 5 s (seen in CI: a ReadTimeout while the browser asked for the same five figures)."""
SCREENSHOTS = Path(os.environ.get("MOGASLAM_SCREENSHOTS", Path(__file__).resolve().parents[1] / "screenshots"))


def _browser_missing() -> str | None:
    try:
        import playwright  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install -e '.[test]')"
    if not Path(CHROMIUM).exists():
        return "no chromium (apt-get install chromium; .ci/run does)"
    return None


@pytest.fixture
def browser():
    missing = _browser_missing()
    if missing:
        if os.environ.get("CI"):
            pytest.fail(f"the browser test must run in CI: {missing}")
        pytest.skip(missing)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        instance = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        yield instance
        instance.close()


def test_the_dashboard_shows_a_study_advance_live(processes, browser):
    _, url = processes.api()
    processes.workers(2, url)
    study = post(
        f"{url}/studies",
        json={
            "name": "dashboard test",
            "setup": 3,
            "ranking": "dr",
            "population": 6,
            "generations": 12,
            "seed": 3,
            "runner": {"name": "simulator", "simulator": {"world": "roboticslab", "odometry": "kobuki"}},
        },
    ).json()["id"]
    page = browser.new_page(viewport={"width": 1300, "height": 1000})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{url}/")
    page.wait_for_selector(f"#studies tr[data-id='{study}']", timeout=15_000)
    page.click(f"#studies tr[data-id='{study}'] a")
    page.wait_for_selector("#pool tbody tr", timeout=60_000)  # a generation finished and its pool is shown
    first = int(page.inner_text("#generation"))
    page.wait_for_function(f"Number(document.getElementById('generation').textContent) > {first}", timeout=60_000)
    # the figures load, the table sorts, a click shows the candidate's map
    page.wait_for_function(FIGURES_LOADED, timeout=30_000)
    assert page.locator("#plots img").count() == 5
    page.click("#pool th[data-key='n_c']")
    values = [float(t) for t in page.locator("#pool tbody tr td:nth-child(7)").all_inner_texts()]
    assert values == sorted(values)
    # pick a survivor (it is in the next generation's pool too) in one turn of the page's script: generations
    # pass every second or two, and the table may be rebuilt between any two steps of the test
    chosen = page.evaluate(
        """(() => { const row = [...document.querySelectorAll('#pool tbody tr')]
              .find((tr) => tr.lastElementChild.textContent === 'yes');
            row.click(); return row.dataset.cid; })()"""
    )
    page.wait_for_function(
        "(() => { const i = document.querySelector('#candidate img');"
        " return i && i.complete && i.naturalWidth > 0; })()",
        timeout=15_000,
    )
    assert page.inner_text("#candidate b") == f"candidate #{chosen}"
    # a refresh (a later generation) keeps the open candidate, the sort, and the chosen row chosen
    pooled = int(page.inner_text("#pooltitle").split("generation ")[1].split(" ")[0])
    page.wait_for_function(
        f"Number(/generation (\\d+)/.exec(document.getElementById('pooltitle').textContent)[1]) > {pooled}",
        timeout=60_000,
    )
    assert page.inner_text("#candidate b") == f"candidate #{chosen}"
    assert "sorted" in page.get_attribute("#pool th[data-key='n_c']", "class")
    selected = page.evaluate("[...document.querySelectorAll('#pool tbody tr.selected')].map((tr) => tr.dataset.cid)")
    present = page.locator(f"#pool tbody tr[data-cid='{chosen}']").count()
    assert selected == [chosen] * present  # chosen wherever it still is, and nothing else
    status = finish(url, study, timeout_s=120)
    assert status["status"] == "finished"
    page.wait_for_function("document.querySelector('#facts .status').textContent === 'finished'", timeout=15_000)
    page.wait_for_function(FIGURES_LOADED, timeout=30_000)
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    assert page.inner_text("#verdict").startswith("Not verified.")
    # a verification of the recommendation leads the box once it is in
    vid = post(f"{url}/studies/{study}/verifications", json={"seeds": 2}).json()["id"]
    wait_until(
        lambda: httpx.get(f"{url}/studies/{study}/verifications/{vid}").json()["status"] == "finished",
        120,
        "the verification",
    )
    page.reload()
    page.wait_for_selector("#verdict b", timeout=30_000)
    page.wait_for_function("document.getElementById('verdict').textContent.startsWith('Verified')", timeout=30_000)
    assert "2 held-out seeds" in page.inner_text("#verifybox") and "roboticslab" in page.inner_text("#verifybox")
    page.screenshot(path=str(SCREENSHOTS / "dashboard-study.png"), full_page=True)
    page.goto(f"{url}/#/")
    page.wait_for_selector(f"#studies tr[data-id='{study}'] .finished", timeout=15_000)
    page.screenshot(path=str(SCREENSHOTS / "dashboard-studies.png"))
    assert not errors, errors


def test_the_api_docs_render_without_internet(processes, browser):
    """Chromium here reaches nothing but loopback: /docs and /redoc must bring their own JavaScript."""
    _, url = processes.api()
    page = browser.new_page()
    outside: list[str] = []
    page.on("request", lambda r: outside.append(r.url) if not r.url.startswith(url) else None)
    page.goto(f"{url}/docs")
    page.wait_for_selector(".swagger-ui .opblock-summary-path", timeout=30_000)  # the routes, from openapi.json
    assert "/studies" in page.inner_text(".swagger-ui")
    page.goto(f"{url}/redoc")
    page.wait_for_selector("redoc h1, [role=navigation]", timeout=30_000)
    assert "mogaslam" in page.inner_text("body")
    # nothing but blobs the pages make themselves, and ReDoc's "powered by" logo (a broken image offline)
    harmless = ("blob:", "data:", "https://cdn.redoc.ly/redoc/logo-mini.svg")
    assert [u for u in outside if not u.startswith(harmless)] == [], outside
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / "redoc.png"))
    assert httpx.get(f"{url}/docs-assets/../credentials.json").status_code == 404


def test_figures_enlarge_failures_are_listed_and_cancel_needs_the_token(processes, browser):
    _, url = processes.api()
    processes.workers(1, url)
    nowhere = {"name": "simulator", "simulator": {"world": "not_here"}}  # no worker has it: every attempt fails
    broken = post(
        f"{url}/studies",
        json={"name": "broken", "setup": 2, "population": 2, "generations": 1, "retries": 0, "runner": nowhere},
    ).json()["id"]
    assert finish(url, broken)["status"] == "failed"
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{url}/#/studies/{broken}")
    page.wait_for_selector("#failures tbody tr", timeout=30_000)
    # four pool members, one attempt each (a failed study's defaults are no longer wanted, or failed too)
    assert page.locator("#failures tbody tr").count() in (4, 5)
    assert "'not_here' is neither built in" in page.inner_text("#failures")
    assert page.inner_text("#facts .status") == "failed"
    assert "This study failed: every evaluation of generation 0 failed" in page.inner_text("#failedreason")
    assert "not_here" in page.inner_text("#failedreason")
    assert "this generation" not in page.inner_text("#facts")  # no progress bar beside a study that has stopped
    assert page.locator("#plots, #paretobox, #verifybox, #poolbox").count() == 0  # nothing drawn from nothing
    for name in ("fittest", "pareto", "hypervolume", "parameters", "maps"):  # asked anyway, each still answers
        figure = httpx.get(f"{url}/studies/{broken}/plots/{name}.png", timeout=RENDER_TIMEOUT_S)
        assert figure.headers["content-type"] == "image/png", name
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / "dashboard-failed-study.png"), full_page=True)

    spec = {"name": "long", "setup": 3, "population": 6, "generations": 50, "seed": 2}
    running = post(f"{url}/studies", json=spec).json()["id"]
    page.goto(f"{url}/#/studies/{running}")  # the same page: the hash changes, the study's page is rebuilt
    page.wait_for_selector("h1:has-text('long')", timeout=15_000)
    page.wait_for_function(FIGURES_LOADED + " && document.querySelectorAll('#plots img').length === 5", timeout=60_000)
    page.wait_for_selector("#pool tbody tr", timeout=60_000)
    # at 1,280 px everything fits: the pool's every column (η last) and no sideways scrolling of the page
    fits = page.evaluate(
        """(() => { const box = document.getElementById('poolbox'), page = document.documentElement;
            return [box.scrollWidth - box.clientWidth, page.scrollWidth - window.innerWidth]; })()"""
    )
    page.screenshot(path=str(SCREENSHOTS / "dashboard-1280.png"), full_page=True)
    assert fits == [0, 0], fits
    page.click("#plot-maps")
    page.wait_for_function(
        "(() => { const i = document.querySelector('#lightbox:not([hidden]) img');"
        " return i && i.complete && i.naturalWidth > 0; })()",
        timeout=10_000,
    )
    page.screenshot(path=str(SCREENSHOTS / "dashboard-enlarged.png"))
    page.keyboard.press("Escape")
    page.wait_for_selector("#lightbox", state="hidden", timeout=10_000)

    answers = iter(["not-the-token", API_TOKEN])
    page.on("dialog", lambda dialog: dialog.accept(next(answers)))
    page.click("#cancel")
    page.wait_for_function("document.getElementById('notice').textContent.includes('refused')", timeout=15_000)
    assert httpx.get(f"{url}/studies/{running}").json()["status"] == "running"  # a wrong token changes nothing
    page.click("#cancel")
    page.wait_for_function("document.querySelector('#facts .status').textContent === 'cancelled'", timeout=60_000)
    assert not errors, errors


def _point_on_page(page, candidate: int) -> tuple[float, float]:
    """Where the Pareto view draws a member, in page pixels (from the chart's own scales)."""
    return tuple(
        page.evaluate(
            """(cid) => { const v = state.pareto, u = v.chart.plot, m = v.members.find((x) => x.candidate === cid);
                const r = u.over.getBoundingClientRect(), [x, y] = v.axes;
                return [r.left + u.valToPos(m.objectives[x], 'x'), r.top + u.valToPos(m.objectives[y], 'y')]; }""",
            candidate,
        )
    )


def test_the_pareto_view_hovers_zooms_and_opens_maps_and_studies_compare_side_by_side(processes, browser):
    _, url = processes.api()
    processes.workers(2, url)
    body = {"setup": 2, "population": 6, "generations": 4, "seed": 5}
    studies = {
        r: post(f"{url}/studies", json={**body, "name": f"{r} run", "ranking": r}).json()["id"] for r in ("dc", "dr")
    }
    for study in studies.values():
        assert finish(url, study)["status"] == "finished"
    page = browser.new_page(viewport={"width": 1300, "height": 1000})
    errors: list[str] = []
    outside: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("request", lambda r: outside.append(r.url) if not r.url.startswith(url) else None)
    study = studies["dr"]
    record = httpx.get(f"{url}/studies/{study}/generations/3").json()
    for m in record["members"]:  # setup 2: a parent's one map, made generations ago, is its map in generation 3
        map_png = f"{url}/studies/{study}/candidates/{m['candidate']}/map.png?generation=3"
        assert httpx.get(map_png, timeout=RENDER_TIMEOUT_S).status_code == 200
    page.goto(f"{url}/#/studies/{study}")
    page.wait_for_function("state.pareto && state.pareto.members.length > 0", timeout=30_000)
    assert page.evaluate("state.pareto.members.length") == len(record["members"])

    # hover: the tooltip names the candidate with its parameters and objectives (one drawn apart from the others)
    at = {m["candidate"]: _point_on_page(page, m["candidate"]) for m in record["members"]}
    apart = lambda c: min(((at[c][0] - p[0]) ** 2 + (at[c][1] - p[1]) ** 2) ** 0.5 for o, p in at.items() if o != c)  # noqa: E731
    member = max(record["members"], key=lambda m: (m["nondominated"], apart(m["candidate"])))
    page.mouse.move(*_point_on_page(page, member["candidate"]))
    page.wait_for_selector("#pareto-tip:not([hidden])", timeout=5_000)
    tip = page.inner_text("#pareto-tip")
    assert f"candidate #{member['candidate']}" in tip and ("rank 0" in tip) == member["nondominated"]
    assert "Kp/MaxDepth" in tip and f"n_c {member['objectives']['n_c']:g}" in tip.replace(".000", "")
    page.wait_for_function(FIGURES_LOADED, timeout=30_000)
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / "dashboard-pareto-hover.png"))
    # click: its map opens beside the pool
    page.mouse.click(*_point_on_page(page, member["candidate"]))
    page.wait_for_function(
        "(() => { const i = document.querySelector('#candidate img');"
        " return i && i.complete && i.naturalWidth > 0; })()",
        timeout=15_000,
    )
    assert page.inner_text("#candidate b") == f"candidate #{member['candidate']}"

    # no point sits on an axis: both scales reach past the extreme members
    margins = page.evaluate(
        """(() => { const v = state.pareto, s = v.chart.plot.scales, [x, y] = v.axes;
            const at = (k) => v.members.map((m) => m.objectives[k]);
            return [Math.min(...at(x)) - s.x.min, s.x.max - Math.max(...at(x)),
                    Math.min(...at(y)) - s.y.min, s.y.max - Math.max(...at(y))]; })()"""
    )
    assert all(m > 0 for m in margins), margins
    # zoom: drag a rectangle; a refresh keeps it; a double-click zooms out
    full = page.evaluate("[state.pareto.chart.plot.scales.x.min, state.pareto.chart.plot.scales.x.max]")
    box = page.locator("#pareto-chart .u-over").bounding_box()
    page.mouse.move(box["x"] + box["width"] * 0.1, box["y"] + box["height"] * 0.1)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] * 0.5, box["y"] + box["height"] * 0.6, steps=8)
    page.mouse.up()
    zoomed = page.evaluate("[state.pareto.chart.plot.scales.x.min, state.pareto.chart.plot.scales.x.max]")
    assert zoomed[1] - zoomed[0] < 0.6 * (full[1] - full[0])
    page.evaluate("state.pareto.show(state.record)")  # what every refresh does
    assert page.evaluate("[state.pareto.chart.plot.scales.x.min, state.pareto.chart.plot.scales.x.max]") == zoomed
    page.mouse.dblclick(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.wait_for_function(
        f"state.pareto.chart.plot.scales.x.max - state.pareto.chart.plot.scales.x.min > {0.9 * (full[1] - full[0])}"
    )
    # another pair of objectives
    page.select_option("#pareto-y", "eta")
    assert page.evaluate("state.pareto.axes") == ["n_c", "eta"]
    assert page.evaluate("state.pareto.chart.plot.axes.map((a) => a.label)") == ["n_c", "eta"]
    assert page.evaluate("state.pareto.chart.plot.data[0].length") == len(record["members"])

    # side by side: tick both studies, compare
    page.goto(f"{url}/#/")
    for sid in studies.values():
        page.wait_for_selector(f"#studies .pick[data-id='{sid}']", timeout=15_000)
        page.click(f"#studies .pick[data-id='{sid}']")
    assert page.locator("#studies .pick:checked").count() == 2  # ticking did not open the study
    page.click("#compare")
    page.wait_for_function("state.curves && state.curves[1] && state.curves[1].chart", timeout=30_000)
    hypervolumes = page.evaluate("state.curves[0].chart.plot.data.slice(1)")
    for series, sid in zip(hypervolumes, studies.values(), strict=True):
        assert series == [g["hypervolume"] for g in httpx.get(f"{url}/studies/{sid}/generations").json()]
    legend = page.inner_text("#hvchart")
    assert "dc run (DC)" in legend and "dr run (DR)" in legend
    assert "same reference point" in page.inner_text("#hvnote")  # one seed, one setup: the heights compare
    page.select_option("#objective", "n_e")
    fittest = page.evaluate("state.curves[1].chart.plot.data[2]")
    assert fittest == [
        g["fittest"]["objectives"]["n_e"] for g in httpx.get(f"{url}/studies/{studies['dr']}/generations").json()
    ]
    page.screenshot(path=str(SCREENSHOTS / "dashboard-compare.png"), full_page=True)
    assert outside == [] and not errors, (outside, errors)


def test_the_charting_library_is_vendored_as_recorded_and_nothing_comes_from_a_cdn():
    import hashlib
    import re

    static = Path(__file__).resolve().parents[1] / "api" / "static"
    recorded = dict(re.findall(r"`(uplot\.[a-z.]+)`.*?sha256 `([0-9a-f]{64})`", (static / "VENDORED.md").read_text()))
    assert set(recorded) == {"uplot.iife.min.js", "uplot.min.css"}
    for name, digest in recorded.items():
        assert hashlib.sha256((static / name).read_bytes()).hexdigest() == digest, name
    assert "MIT License" in (static / "uplot.LICENSE").read_text()
    page = (static / "index.html").read_text()
    assert re.findall(r'(?:src|href)="([^"#]+)"', page) == [
        "/static/uplot.min.css",
        "/static/style.css",
        "/static/uplot.iife.min.js",
        "/static/charts.js",
        "/static/app.js",
    ]
