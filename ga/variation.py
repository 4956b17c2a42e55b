"""Variation operators (thesis 6.2.3): one child per parent by re-drawing one gene; crossover is opt-in."""

from __future__ import annotations

import numpy as np

from ga.space import Gene, ParameterSpace, Params


def _mutable(gene: Gene) -> bool:
    return gene.high > gene.low


def _redraw(gene: Gene, current: float, rng: np.random.Generator) -> float | int:
    """A uniform draw over the gene's bounds that differs from `current` (ints: uniform over the others)."""
    if gene.kind == "int":
        low, high = int(gene.low), int(gene.high)
        value = int(rng.integers(low, high, endpoint=False))  # one of high - low values, the current excluded
        return value + 1 if value >= current else value
    while True:
        value = float(rng.uniform(gene.low, gene.high))
        if value != current:
            return value


def mutate_one_gene(params: Params, space: ParameterSpace, rng: np.random.Generator) -> Params:
    """A copy of `params` with exactly one gene, chosen uniformly among those with room to move, re-drawn.

    A space whose every gene has low == high has nothing to mutate; the copy is returned unchanged.
    """
    child = dict(params)
    candidates = [g for g in space.genes if _mutable(g)]
    if not candidates:
        return child
    gene = candidates[int(rng.integers(len(candidates)))]
    child[gene.name] = _redraw(gene, params[gene.name], rng)
    return child


def uniform_crossover(a: Params, b: Params, space: ParameterSpace, rng: np.random.Generator) -> Params:
    """Each gene from `a` or `b` with equal probability."""
    take_b = rng.random(len(space.genes)) < 0.5
    return {g.name: (b if pick else a)[g.name] for g, pick in zip(space.genes, take_b, strict=True)}


def make_children(
    parents: list[Params], space: ParameterSpace, rng: np.random.Generator, crossover_rate: float = 0.0
) -> list[Params]:
    """One child per parent, in parent order: optional crossover with a random mate, then one-gene mutation."""
    children = []
    for i, parent in enumerate(parents):
        base = parent
        if crossover_rate > 0 and len(parents) > 1 and rng.random() < crossover_rate:
            mate = int(rng.integers(len(parents) - 1))
            base = uniform_crossover(parent, parents[mate + (mate >= i)], space, rng)
        children.append(mutate_one_gene(base, space, rng))
    return children
