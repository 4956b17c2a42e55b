"""The figures: user text is drawn as text, concurrent requests never share matplotlib state, like is compared
with like, and every map carries a scale bar and a legend."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np
from test_engine import OBJECTIVES, config, synthetic

from api import plots
from ga import run_to_end, start
from slam_runner.maps import render
from slam_runner.maps.occupancy import OccupancyMap

PNG = b"\x89PNG"


def _records():
    return run_to_end(start(config(generations=4)), synthetic).history


def test_a_study_name_with_dollars_is_drawn_not_parsed_as_mathtext():
    records = _records()
    for name in ("price $5 $x^{", "a $\\frac{1}{0}$ b", "$", "$$", "50% \\$ _^"):
        assert plots.png(plots.fittest_figure(records, OBJECTIVES, name)).startswith(PNG)
    assert plots.maps_plot([("best $#1 (unclosed", None)]).startswith(PNG)


def test_concurrent_plot_requests_all_succeed():
    """pyplot's state machine is global: from threads it raised or mixed figures about 1 request in 8."""
    records = _records()
    jobs = [
        lambda: plots.png(plots.fittest_figure(records, OBJECTIVES, "study")),
        lambda: plots.pareto_plot(records[-1], OBJECTIVES),
        lambda: plots.png(plots.hypervolume_figure(records, [100.0, 100.0, 1.0])),
    ] * 8
    with ThreadPoolExecutor(max_workers=8) as pool:
        images = list(pool.map(lambda job: job(), jobs))
    assert all(image.startswith(PNG) for image in images)
    by_kind = [images[i::3] for i in range(3)]
    assert all(len(set(kind)) == 1 for kind in by_kind)  # each figure drawn alone: identical bytes every time


def _legend(figure) -> list[str]:
    return [t.get_text() for t in figure.axes[0].get_legend().get_texts()]


def test_the_fittest_curve_is_set_beside_the_defaults_over_as_many_held_out_runs_as_the_verification_made():
    records = _records()
    one_run = plots.fittest_figure(records, OBJECTIVES, "s", default=dict.fromkeys(OBJECTIVES, 1.0), noisy=True)
    assert any(t.startswith("defaults: one run") for t in _legend(one_run))
    runs = [("default", dict.fromkeys(OBJECTIVES, v)) for v in (1.0, 1.2, 0.9, 1.1)]
    runs += [("candidate", dict.fromkeys(OBJECTIVES, v)) for v in (0.8, 0.9, 1.0, 0.7)]
    verified = plots.held_out(runs, candidate=3)
    assert verified is not None and verified.defaults[OBJECTIVES[0]][2] == 4
    legend = _legend(plots.fittest_figure(records, OBJECTIVES, "s", dict.fromkeys(OBJECTIVES, 1.0), True, verified))
    assert "defaults: mean ± sd, 4 held-out runs" in legend and "#3 verified: mean ± sd, 4 held-out runs" in legend
    assert not any("one run" in t for t in legend)
    assert plots.held_out(runs[:4], candidate=3) is None  # no candidate run: nothing to set beside


def test_the_hypervolume_figure_compares_one_point_with_one_point():
    records = _records()
    alone = [1.0] * len(records)
    figure = plots.hypervolume_figure(records, [100.0, 100.0, 1.0], alone, default_volume=0.5)
    assert _legend(figure) == ["front", "fittest alone (one point)", "defaults alone (one point)"]
    lines = figure.axes[0].get_lines()
    assert not [line for line in lines if len(set(line.get_ydata())) == 1 and len(line.get_ydata()) == 2]  # no bar


def test_a_study_with_nothing_succeeded_draws_a_notice_not_empty_axes():
    failed = [r.model_copy(update={"fittest": None, "best": None, "hypervolume": None}) for r in _records()]
    for figure in (plots.fittest_figure(failed, OBJECTIVES, "s"), plots.hypervolume_figure(failed, None)):
        assert not figure.axes[0].axison and "no evaluation succeeded" in figure.axes[0].texts[0].get_text()


def _scale_bar_length(picture: np.ndarray) -> int:
    """The longest run of black pixels on one row of the picture's lower-left corner (its scale bar)."""
    corner = picture[-14:, :200].max(axis=2) < 40  # black, not a coloured path
    longest = 0
    for row in corner:
        run = 0
        for black in row:
            run = run + 1 if black else 0
            longest = max(longest, run)
    return longest


def test_a_runs_map_and_the_agreement_picture_carry_a_scale_bar_and_legends():
    grid = np.full((160, 200), -1, np.int8)  # 6 x 8 m of walled free space at 5 cm, unknown around it
    grid[20:140, 20:180] = 0
    grid[20:140, 20] = grid[20:140, 179] = grid[20, 20:180] = grid[139, 20:180] = 100
    occupancy = OccupancyMap(grid, 0.05)
    path = np.array([[1.0, 1.0, 0.0], [3.0, 2.0, 0.0], [5.0, 4.0, 0.0]])
    picture = cv2.imdecode(np.frombuffer(render.map_picture(occupancy, path, path, []), np.uint8), cv2.IMREAD_COLOR)
    legend_rows = 8 + 16 * 3
    above_legend = picture[:-legend_rows]
    assert abs(_scale_bar_length(above_legend) - round(render.SCALE / 0.05)) <= 6  # 1 m, and the line's caps
    agreement = render.agreement_picture(occupancy, occupancy, "caption")
    image = cv2.imdecode(np.frombuffer(agreement, np.uint8), cv2.IMREAD_COLOR)
    band = image[-(8 + 16 * 3) :]
    for colour in (render.SOURCE_ONLY_BGR, render.RUN_ONLY_BGR):  # the overlay's colours, named in its legend
        assert (band == np.array(colour, np.uint8)).all(axis=2).any()
    assert _scale_bar_length(image[: -(8 + 16 * 3) - 24]) > 0
