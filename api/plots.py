"""Pictures of a study (matplotlib, Agg): the thesis's figures, as PNG bytes."""

from __future__ import annotations

import io
import itertools
import threading
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from api.store import StudyStore
from ga import GenerationRecord
from slam_runner.maps.codec import MapRefused, occupancy_from_zlib

LABELS = {
    "n_c": "corners n_c",
    "n_e": "contours n_e",
    "eta": "occupied share of local maps η",
    "eta_canvas": "occupied share of the map η_canvas",
}
"""Plain text, no mathtext: its parser is not thread-safe either."""
NOISY_NOTE = "setup 3: every generation is re-run with new seeds, so the curve zig-zags with noise; read its trend"
RENDERING = threading.Lock()
"""Figures are separate objects, but matplotlib's text layout caches are shared: one figure is drawn at a time
(a plot takes ~0.1–0.3 s; concurrent requests wait their turn instead of failing)."""


def _subplots(*grid: int, figsize: tuple[float, float], **kwargs):
    """A figure of its own and its axes: never pyplot's global state machine, which is not thread-safe (the API
    draws plots for concurrent requests)."""
    figure = Figure(figsize=figsize)
    return figure, figure.subplots(*grid, **kwargs)


USER_TEXT = {"parse_math": False}
"""For text a user wrote (a study's name, captions with parameter values): drawn as it is, `$` never starts
mathtext (which raises on unbalanced or unknown commands)."""


def png(figure: Figure) -> bytes:
    """A figure as PNG bytes (the figure functions return figures, so a test can read what they drew)."""
    buffer = io.BytesIO()
    with RENDERING:
        figure.tight_layout()
        figure.savefig(buffer, format="png", dpi=100, bbox_inches="tight")
    return buffer.getvalue()


def _generation_axis(axis, records: list[GenerationRecord]) -> None:
    """Whole generations on x, half a generation of room at each end (one generation is not drawn on −0.04…0.04)."""
    axis.xaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
    axis.set_xlim(records[0].generation - 0.5, records[-1].generation + 0.5)


def _empty_figure(message: str) -> Figure:
    figure, axis = _subplots(figsize=(6, 1.5))
    axis.axis("off")
    axis.text(0.5, 0.5, message, ha="center", va="center")
    return figure


def _empty(message: str) -> bytes:
    return png(_empty_figure(message))


@dataclass(frozen=True)
class HeldOut:
    """A verification's runs, per objective: (mean, standard deviation, runs) of the defaults and of the verified
    candidate on the same held-out seeds — the like-with-like comparison a single default run is not."""

    candidate: int
    defaults: dict[str, tuple[float, float, int]]
    verified: dict[str, tuple[float, float, int]]


def held_out(runs: list[tuple[str, dict[str, float]]], candidate: int) -> HeldOut | None:
    """`runs` as (role, values) of one world's successful verification runs; None without a run of each role."""
    by_role: dict[str, dict[str, list[float]]] = {"candidate": {}, "default": {}}
    for role, values in runs:
        for name, value in values.items():
            by_role[role].setdefault(name, []).append(value)
    if not by_role["candidate"] or not by_role["default"]:
        return None

    def spread(values: dict[str, list[float]]) -> dict[str, tuple[float, float, int]]:
        return {
            k: (float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0, len(v)) for k, v in values.items()
        }

    return HeldOut(candidate, spread(by_role["default"]), spread(by_role["candidate"]))


def fittest_figure(
    records: list[GenerationRecord],
    objectives: list[str],
    title: str,
    default: dict[str, float] | None = None,
    noisy: bool = False,
    verified: HeldOut | None = None,
) -> Figure:
    """Figures 32–48: the fittest candidate's objectives over generations, one panel per objective. The fittest is
    the best of a generation's draws, so it sits below what it would give again; beside it, once the study is
    verified, the defaults' and the recommendation's mean ± standard deviation over the same held-out runs (else
    the defaults' one run, labelled as such)."""
    if not records:
        return _empty_figure("no generation finished yet")
    if all(r.fittest is None for r in records):
        return _empty_figure("no evaluation succeeded: nothing to draw")
    figure, axes = _subplots(len(objectives), 1, figsize=(7, 2.2 * len(objectives)), sharex=True, squeeze=False)
    generations = [r.generation for r in records]
    last = generations[-1]
    for axis, name in zip(axes[:, 0], objectives, strict=True):
        values = [r.member(r.fittest).objectives[name] if r.fittest is not None else np.nan for r in records]
        axis.plot(generations, values, marker="o", markersize=3, label="fittest (best draw of its generation)")
        if verified is not None and name in verified.defaults and name in verified.verified:
            mean, sd, n = verified.defaults[name]
            axis.axhspan(mean - sd, mean + sd, color="#999", alpha=0.25, linewidth=0)
            label = f"defaults: mean ± sd, {n} held-out runs"
            axis.axhline(mean, color="#555", linestyle="--", linewidth=1, label=label)
            mean, sd, n = verified.verified[name]
            label = f"#{verified.candidate} verified: mean ± sd, {n} held-out runs"
            axis.errorbar([last], [mean], yerr=[sd], fmt="s", color="#c0392b", capsize=4, markersize=5, label=label)
        elif default and name in default:
            label = "defaults: one run" + (" (generation 0's noise; verify for mean ± sd)" if noisy else "")
            axis.axhline(default[name], color="#777", linestyle="--", linewidth=1, label=label)
        axis.set_ylabel(LABELS.get(name, name))
        axis.grid(alpha=0.3)
    if default or verified:
        axes[0, 0].legend(loc="best", fontsize=7)
    axes[-1, 0].set_xlabel("generation" + (f"\n{NOISY_NOTE}" if noisy else ""))
    _generation_axis(axes[-1, 0], records)
    axes[0, 0].set_title(f"{title}: evolution of the fittest candidate (lower is better)", **USER_TEXT)
    return figure


def pareto_plot(record: GenerationRecord | None, objectives: list[str]) -> bytes:
    """Figures 39 and 46: a generation's pool, the non-dominated (rank 0) members highlighted."""
    if record is None:
        return _empty("no generation finished yet")
    members = [m for m in record.members if m.objectives is not None]
    if not members:
        return _empty(f"no member of generation {record.generation} succeeded: nothing to draw")
    pairs = list(itertools.combinations(objectives, 2)) or [(objectives[0], objectives[0])]
    figure, axes = _subplots(1, len(pairs), figsize=(4.6 * len(pairs), 3.8), squeeze=False)
    for axis, (a, b) in zip(axes[0], pairs, strict=True):
        for front, colour, label in ((False, "#9aa", "dominated"), (True, "#d33", "rank 0 (Pareto front)")):
            chosen = [m for m in members if m.nondominated == front]
            axis.scatter(
                [m.objectives[a] for m in chosen],
                [m.objectives[b] for m in chosen],
                c=colour,
                s=22,
                label=label,
                edgecolors="none",
            )
        axis.set_xlabel(LABELS.get(a, a))
        axis.set_ylabel(LABELS.get(b, b))
        axis.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=2, fontsize=9, bbox_to_anchor=(0.5, -0.06))
    figure.suptitle(f"generation {record.generation}: pool of {len(record.members)}, Pareto front in red")
    return png(figure)


def hypervolume_figure(
    records: list[GenerationRecord],
    reference: list[float] | None,
    fittest_volumes: list[float | None] | None = None,
    default_volume: float | None = None,
    noisy: bool = False,
) -> Figure:
    """Each generation's front's hypervolume (higher is better). A front's volume grows with its size, so the
    defaults (one point) are compared with one point too: each generation's fittest alone (a line) against the
    defaults alone (a marker at generation 0, where their run was made)."""
    if not records:
        return _empty_figure("no generation finished yet")
    if all(r.hypervolume is None for r in records):
        return _empty_figure("no evaluation succeeded: no hypervolume")
    figure, axis = _subplots(figsize=(7, 3.2))
    generations = [r.generation for r in records]
    axis.plot(generations, [r.hypervolume or 0 for r in records], marker="o", markersize=3, label="front")
    if fittest_volumes is not None:
        volumes = [np.nan if v is None else v for v in fittest_volumes]
        axis.plot(generations, volumes, color="#3c9d5d", linewidth=1, label="fittest alone (one point)")
    if default_volume is not None:
        axis.plot([records[0].generation], [default_volume], "D", color="#555", label="defaults alone (one point)")
    axis.legend(loc="lower right", fontsize=8)
    axis.set_xlabel("generation" + (f"\n{NOISY_NOTE}" if noisy else ""))
    _generation_axis(axis, records)
    axis.set_ylabel("hypervolume")
    ref = ", ".join(f"{v:.3g}" for v in reference) if reference else "–"
    axis.set_title(f"hypervolume of each generation's front, higher is better (reference {ref})")
    axis.grid(alpha=0.3)
    return figure


def parameters_plot(store: StudyStore, study: str, records: list[GenerationRecord]) -> bytes:
    """Every surviving parameter value per generation (dots) and the fittest's (line)."""
    if not records:
        return _empty("no generation finished yet")
    if all(r.fittest is None for r in records):
        return _empty("no evaluation succeeded: nothing to draw")
    ids = sorted({m.candidate for r in records for m in r.members if m.survived})
    candidates = store.candidates(study, ids)
    names = list(store.spec(study).parameter_space().names)
    figure, axes = _subplots(len(names), 1, figsize=(7, 2.1 * len(names)), sharex=True, squeeze=False)
    for axis, name in zip(axes[:, 0], names, strict=True):
        xs, ys = [], []
        for r in records:
            for m in r.members:
                if m.survived:
                    xs.append(r.generation)
                    ys.append(candidates[m.candidate].params[name])
        axis.scatter(xs, ys, s=6, c="#9aa", edgecolors="none", label="survivors")
        fittest = [candidates[r.fittest].params[name] if r.fittest in candidates else np.nan for r in records]
        axis.plot([r.generation for r in records], fittest, c="#d33", label="fittest")
        axis.set_ylabel(name)
        axis.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("generation")
    _generation_axis(axes[-1, 0], records)
    axes[0, 0].set_title("parameter values over generations")
    return png(figure)


def maps_plot(maps: list[tuple[str, str | None]]) -> bytes:
    """Figures 51–52: maps side by side at one scale, each with a 1 m bar and its own metrics under it;
    `maps` holds (caption, zlib PGM or None)."""
    from slam_runner.maps.metrics import map_metrics

    figure, axes = _subplots(1, len(maps), figsize=(4 * len(maps), 4.8), squeeze=False)
    for axis, (caption, encoded) in zip(axes[0], maps, strict=True):
        axis.set_xticks([])
        axis.set_yticks([])
        axis.set_title(caption, fontsize=10, **USER_TEXT)
        if encoded is None:
            axis.text(0.5, 0.5, "no map", ha="center", va="center", transform=axis.transAxes)
            continue
        try:
            occupancy = occupancy_from_zlib(encoded)
        except MapRefused as exc:  # stored before outcomes were checked: said, not drawn
            axis.text(0.5, 0.5, f"map refused:\n{exc}", ha="center", va="center", transform=axis.transAxes, wrap=True)
            continue
        image = occupancy.to_image()
        rows, cols = np.nonzero(image != 205)
        if rows.size:
            image = image[max(rows.min() - 8, 0) : rows.max() + 8, max(cols.min() - 8, 0) : cols.max() + 8]
        axis.imshow(image, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
        metre_px = 1.0 / occupancy.resolution_m
        x0, y0 = 4, image.shape[0] - 6  # image axes: x right, y down
        axis.plot([x0, x0 + metre_px], [y0, y0], color="#c0392b", linewidth=3, solid_capstyle="butt")
        axis.text(
            x0 + metre_px / 2,
            y0 - 3,
            "1 m",
            color="#c0392b",
            ha="center",
            va="bottom",
            fontsize=9,
            bbox={"facecolor": "white", "edgecolor": "none", "pad": 1, "alpha": 0.8},
        )
        metrics = map_metrics(occupancy)
        axis.set_xlabel(
            f"n_c {metrics.n_c}   n_e {metrics.n_e}   η_canvas {metrics.eta_canvas:.4f}\n"
            f"known {metrics.coverage_m2:.1f} m² at {occupancy.resolution_m * 100:g} cm/cell",
            fontsize=9,
        )
    return png(figure)
