"""The dashboard in a real headless browser (Debian's chromium, driven by Playwright)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import httpx
import pytest
from conftest import API_TOKEN, finish, post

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
    assert finish(url, broken)["status"] == "finished"
    page = browser.new_page(viewport={"width": 1300, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{url}/#/studies/{broken}")
    page.wait_for_selector("#failures tbody tr", timeout=30_000)
    assert page.locator("#failures tbody tr").count() == 5  # four pool members and the defaults, one attempt each
    assert "'not_here' is neither built in" in page.inner_text("#failures")
    for name in ("fittest", "pareto", "hypervolume", "parameters", "maps"):  # a study with no map still draws
        assert httpx.get(f"{url}/studies/{broken}/plots/{name}.png").headers["content-type"] == "image/png", name
    page.wait_for_function(FIGURES_LOADED, timeout=30_000)
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / "dashboard-failures.png"), full_page=True)

    spec = {"name": "long", "setup": 3, "population": 6, "generations": 50, "seed": 2}
    running = post(f"{url}/studies", json=spec).json()["id"]
    page.goto(f"{url}/#/studies/{running}")  # the same page: the hash changes, the study's page is rebuilt
    page.wait_for_selector("h1:has-text('long')", timeout=15_000)
    page.wait_for_function(FIGURES_LOADED + " && document.querySelectorAll('#plots img').length === 5", timeout=60_000)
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
