"""Seeds and generators derived from the study seed, so any step can be recomputed after a crash."""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=1 << 16)
def evaluation_seed(study_seed: int, generation: int, candidate_id: int) -> int:
    """The run seed of candidate `candidate_id` evaluated in `generation`: a pure function of the three (so
    remembered: a controller asks for the same seeds at every step of a generation, and a SeedSequence costs
    ~20 µs)."""
    state = np.random.SeedSequence([study_seed, generation, candidate_id]).generate_state(1, dtype=np.uint32)
    return int(state[0] >> 1)  # 31 bits: fits every consumer's signed int


PAIRED_STREAM = 0x70616972
"""Keeps a generation's shared seed apart from every candidate's own (no candidate id reaches it)."""


def generation_seed(study_seed: int, generation: int) -> int:
    """The one run seed every evaluation of `generation` shares in a paired study (common random numbers): two
    candidates of a generation then meet the same odometry and sensor noise, so they differ by their
    parameters, not by their routes; the next generation draws new noise."""
    return evaluation_seed(study_seed, generation, PAIRED_STREAM)


def run_seed(study_seed: int, generation: int, candidate_id: int, paired: bool) -> int:
    """The seed an evaluation runs on: the generation's shared one if paired, else the candidate's own."""
    return generation_seed(study_seed, generation) if paired else evaluation_seed(study_seed, generation, candidate_id)


def race_seed(study_seed: int, generation: int, run: int) -> int:
    """The seed of run `run` of every member of a racing generation: exactly the seeds `repeats: k` gives a
    paired generation's evaluation (its repeat r), so racing and repeating meet the same noise run for run."""
    return repeat_seed(generation_seed(study_seed, generation), run)


def repeat_seed(seed: int, repeat: int) -> int:
    """The seed of run `repeat` of an evaluation that repeats its runs (`repeats: k`): repeat 0 keeps the
    request's seed; the others are drawn from (seed, repeat), independent of each other."""
    if repeat == 0:
        return seed
    return int(np.random.SeedSequence([seed, repeat]).generate_state(1, np.uint32)[0])


def study_generator(study_seed: int) -> np.random.Generator:
    """The generator for the study's own random choices (initial population, variation)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([study_seed, 0x6D6F6761])))


def generator_from_state(state: dict) -> np.random.Generator:
    bit_generator = np.random.PCG64()
    bit_generator.state = state
    return np.random.Generator(bit_generator)


def generator_state(rng: np.random.Generator) -> dict:
    """The JSON-able state of a PCG64 generator (big ints stay exact in JSON)."""
    return dict(rng.bit_generator.state)


HELD_OUT_STREAM = 0x686F6C64


def held_out_seeds(study_seed: int, number: int, count: int, used: set[int]) -> list[int]:
    """`count` run seeds for a study's verification `number` that no run of the study used: drawn from their own
    stream (study seed, HELD_OUT_STREAM, number) and every draw found in `used` (the seeds the study's runs
    recorded) skipped, so no verification run replays noise the search has seen."""
    sequence = np.random.SeedSequence([study_seed, HELD_OUT_STREAM, number])
    seeds: list[int] = []
    while len(seeds) < count:
        for value in sequence.generate_state(2 * count, dtype=np.uint32) >> 1:
            if int(value) not in used and int(value) not in seeds and len(seeds) < count:
                seeds.append(int(value))
        sequence = sequence.spawn(1)[0]  # a rare collision: draw on from a child stream
    return seeds
