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
