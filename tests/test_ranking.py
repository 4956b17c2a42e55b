import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ga import RANKERS, SwitchingFitness, dominance_count, dominance_rank, make_ranker

pools = st.integers(2, 30).flatmap(lambda n: arrays(np.float64, (n, 3), elements=st.integers(0, 9).map(float)))


@pytest.mark.parametrize("name", sorted(RANKERS))
@given(F=pools)
def test_every_method_orders_a_permutation_deterministically(name, F):
    ranker = make_ranker(name)
    ids = np.arange(F.shape[0])
    a, b = ranker.rank(F, ids, 3), ranker.rank(F, ids, 3)
    assert sorted(a.order.tolist()) == ids.tolist()
    assert (a.order == b.order).all()


@given(F=pools)
def test_dc_orders_by_count_then_id(F):
    ids = np.arange(F.shape[0])
    order = make_ranker("dc").rank(F, ids, 0).order
    count = dominance_count(F)
    keys = [(-count[i], i) for i in order]
    assert keys == sorted(keys)


@given(F=pools)
def test_dr_puts_the_front_first(F):
    order = make_ranker("dr").rank(F, np.arange(F.shape[0]), 0).order
    rank = dominance_rank(F)
    assert [rank[i] for i in order] == sorted(rank)


def test_failed_rows_come_last_whatever_the_method():
    F = np.array([[np.inf, np.inf, np.inf], [5, 5, 5], [np.inf, 1, 1], [1, 1, 1]], dtype=float)
    for name in RANKERS:
        order = make_ranker(name).rank(F, np.arange(4), 0).order.tolist()
        assert order[:2] == [3, 1] and set(order[2:]) == {0, 2}, name


def test_sf_switching_schedule():
    sf = SwitchingFitness(switch_every=5)
    assert [sf.objective_index(g, 3) for g in range(16)] == [0] * 5 + [1] * 5 + [2] * 5 + [0]
    F = np.array([[1, 9, 5], [9, 1, 5], [5, 5, 1]], dtype=float)
    assert sf.rank(F, np.arange(3), 0).order[0] == 0
    assert sf.rank(F, np.arange(3), 5).order[0] == 1
    assert sf.rank(F, np.arange(3), 12).order[0] == 2


def test_ties_go_to_the_lower_id():
    F = np.array([[1, 1], [1, 1], [1, 1]], dtype=float)
    for name in RANKERS:
        assert make_ranker(name).rank(F, np.array([7, 3, 5]), 0).order.tolist() == [1, 2, 0]


def test_nsga2_prefers_front_then_spread():
    F = np.array([[0, 4], [1, 3], [2, 2.9], [4, 0], [3, 3], [5, 5]], dtype=float)
    ranking = make_ranker("nsga2").rank(F, np.arange(6), 0)
    assert ranking.score.tolist() == [0, 0, 0, 0, 1, 2]
    assert set(ranking.order[:2].tolist()) == {0, 3}  # extremes have infinite crowding
    assert ranking.order[-2:].tolist() == [4, 5]


def test_unknown_method_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown ranking method 'xx'"):
        make_ranker("xx")
