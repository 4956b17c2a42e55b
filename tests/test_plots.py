"""The API's figures: user text is drawn as text, and concurrent requests never share matplotlib state."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

from test_engine import OBJECTIVES, config, synthetic

from api import plots
from ga import run_to_end, start

PNG = b"\x89PNG"


def _records():
    return run_to_end(start(config(generations=4)), synthetic).history


def test_a_study_name_with_dollars_is_drawn_not_parsed_as_mathtext():
    records = _records()
    for name in ("price $5 $x^{", "a $\\frac{1}{0}$ b", "$", "$$", "50% \\$ _^"):
        assert plots.fittest_plot(records, OBJECTIVES, name).startswith(PNG)
    assert plots.maps_plot([("best $#1 (unclosed", None)]).startswith(PNG)


def test_concurrent_plot_requests_all_succeed():
    """pyplot's state machine is global: from threads it raised or mixed figures about 1 request in 8."""
    records = _records()
    jobs = [
        lambda: plots.fittest_plot(records, OBJECTIVES, "study"),
        lambda: plots.pareto_plot(records[-1], OBJECTIVES),
        lambda: plots.hypervolume_plot(records, [100.0, 100.0, 1.0]),
    ] * 8
    with ThreadPoolExecutor(max_workers=8) as pool:
        images = list(pool.map(lambda job: job(), jobs))
    assert all(image.startswith(PNG) for image in images)
    by_kind = [images[i::3] for i in range(3)]
    assert all(len(set(kind)) == 1 for kind in by_kind)  # each figure drawn alone: identical bytes every time
