"""The pool that keeps a worker's bridge between runs hands a bridge back only after a run that finished."""

from __future__ import annotations

import os

import pytest

from slam_runner.backends.bridge_pool import BridgePool


class Bridge:
    """Stands in for a bridge process: alive until closed (or `dies()`), `finished` set by a FINISH."""

    started = 0

    def __init__(self) -> None:
        Bridge.started += 1
        self.timeout_s, self.finished, self.closed, self.dead = 0.0, False, False, False

    def alive(self) -> bool:
        return not (self.closed or self.dead)

    def close(self) -> None:
        self.closed = True

    def finish(self) -> None:
        self.finished = True


def _run(pool: BridgePool, key: str = "rtabmap", *, finish: bool = True) -> Bridge:
    with pool.session(key, Bridge, timeout_s=7.0) as bridge:
        assert bridge.timeout_s == 7.0 and not bridge.finished
        if finish:
            bridge.finish()
    return bridge


def test_a_finished_run_leaves_its_bridge_for_the_next():
    pool = BridgePool()
    first = _run(pool)
    assert pool.idle() == {"rtabmap": first} and not first.closed
    assert _run(pool) is first


def test_a_failed_or_abandoned_run_closes_its_bridge():
    pool = BridgePool()
    with pytest.raises(RuntimeError), pool.session("rtabmap", Bridge, 1.0) as bridge:
        raise RuntimeError("the bridge crashed")
    assert bridge.closed and not pool.idle()
    abandoned = _run(pool, finish=False)  # left without a FINISH: its state is a half-made run
    assert abandoned.closed and not pool.idle()


def test_a_bridge_that_died_while_idle_is_replaced():
    pool = BridgePool()
    first = _run(pool)
    first.dead = True
    second = _run(pool)
    assert second is not first and first.closed


def test_a_bridge_retires_after_its_sessions():
    pool = BridgePool(max_sessions=3)
    bridges = [_run(pool) for _ in range(4)]
    assert bridges[0] is bridges[1] is bridges[2] and bridges[2].closed and bridges[3] is not bridges[0]


def test_keys_keep_their_own_bridges_and_close_all_closes_them():
    pool = BridgePool()
    a, b = _run(pool, "a"), _run(pool, "b")
    assert pool.idle() == {"a": a, "b": b}
    pool.close_all()
    assert a.closed and b.closed and not pool.idle()


def test_a_forked_child_neither_uses_nor_kills_its_parents_bridge():
    pool = BridgePool()
    parents = _run(pool)
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: a run of its own starts a bridge of its own
        mine = _run(pool)
        os.write(write, b"ok" if mine is not parents and not parents.closed else b"no")
        os._exit(0)
    os.waitpid(pid, 0)
    assert os.read(read, 2) == b"ok"
    assert pool.idle() == {"rtabmap": parents} and not parents.closed
