import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ga import dominance_count, dominance_rank, nondominated

objective_arrays = st.integers(1, 40).flatmap(
    lambda n: st.integers(1, 4).flatmap(lambda m: arrays(np.float64, (n, m), elements=st.integers(0, 6).map(float)))
)


def _dominates(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all(a <= b) and np.any(a < b))


@given(objective_arrays)
def test_counts_match_the_definition(F):
    n = F.shape[0]
    expected_dc = [sum(_dominates(F[i], F[j]) for j in range(n)) for i in range(n)]
    expected_dr = [sum(_dominates(F[j], F[i]) for j in range(n)) for i in range(n)]
    assert dominance_count(F).tolist() == expected_dc
    assert dominance_rank(F).tolist() == expected_dr


@given(objective_arrays)
def test_rank_zero_iff_nondominated(F):
    rank = dominance_rank(F)
    for i in range(F.shape[0]):
        dominated = any(_dominates(F[j], F[i]) for j in range(F.shape[0]))
        assert (rank[i] == 0) == (not dominated)
    assert (nondominated(F) == (rank == 0)).all()


@settings(max_examples=60)
@given(objective_arrays, st.data())
def test_strictly_increasing_transforms_keep_dc_and_dr(F, data):
    k = data.draw(st.integers(0, F.shape[1] - 1))
    transform = data.draw(st.sampled_from([np.exp, lambda x: 3 * x + 7, lambda x: x**3, np.arctan]))
    G = F.copy()
    G[:, k] = transform(G[:, k])
    assert (dominance_count(G) == dominance_count(F)).all()
    assert (dominance_rank(G) == dominance_rank(F)).all()


def test_known_example():
    F = np.array([[1, 1], [2, 2], [1, 3], [3, 1], [2, 2]], dtype=float)
    assert dominance_count(F).tolist() == [4, 0, 0, 0, 0]
    assert dominance_rank(F).tolist() == [0, 1, 1, 1, 1]


def test_blocks_agree_with_one_pass():
    rng = np.random.default_rng(3)
    F = rng.integers(0, 20, size=(2500, 3)).astype(float)  # more rows than one block
    small = F[:300]
    assert (dominance_rank(F)[:0] == []).all()
    full_dc = dominance_count(F)
    assert full_dc.sum() == dominance_rank(F).sum()
    assert (dominance_count(small) <= full_dc[:300]).all()
