"""TORO in two dimensions, as RTAB-Map 0.23.8 runs it: the optimiser whose result its optimisation check judges.

RTAB-Map's build here has no g2o or GTSAM, so `Optimizer/Strategy` 0 (TORO) optimises every graph, for
`Optimizer/Iterations` (the launch: 20) at most, stopping early once an iteration improves the error by less than
`Optimizer/Epsilon` (this build's default 1e-5). TORO does not solve the least-squares problem: it descends on a
tree parameterisation with a shrinking step, and 20 iterations leave a large correction spread differently from a
solved graph — which decides whether `RGBD/OptimizeMaxError` passes a closure. A port of
corelib/src/optimizer/toro3d/treeoptimizer2.cpp (`computePreconditioner`, `propagateErrors`, `updatePoseChain`,
`getPose`, `error`), posegraph.hxx (`buildMST`, `fillEdgeInfo`, `sortEdges`) and posegraph2.cpp (`revertEdgeInfo`),
driven as OptimizerTORO.cpp drives it (`initializeOnTree` is not called: the initial poses are kept as given).
"""

from __future__ import annotations

import math

import numba
import numpy as np


def optimise(
    initial: np.ndarray,
    edges: np.ndarray,
    measured: np.ndarray,
    information: np.ndarray,
    iterations: int,
    epsilon: float,
) -> np.ndarray:
    """The poses TORO leaves. `initial` (n, 3) x, y, yaw, node 0 the root (it stays put); `edges` (E, 2) node
    indices, in the order RTAB-Map hands them over (by older node, then newer); `measured` (E, 3) the second
    node's pose in the first's frame; `information` (E, 3, 3) over x, y, yaw."""
    return _optimise(
        np.ascontiguousarray(initial, dtype=np.float64),
        np.ascontiguousarray(edges, dtype=np.int64),
        np.ascontiguousarray(measured, dtype=np.float64),
        np.ascontiguousarray(information, dtype=np.float64),
        int(iterations),
        float(epsilon),
    )


@numba.njit(cache=True)
def _rotation(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    r = np.eye(3)
    r[0, 0], r[0, 1], r[1, 0], r[1, 1] = c, -s, s, c
    return r


@numba.njit(cache=True)
def _residual(p1: np.ndarray, measured: np.ndarray, p2: np.ndarray) -> np.ndarray:
    """Where the edge puts node 2 (t1 · edge) minus where it is, the angle wrapped (treeoptimizer2.cpp)."""
    c, s = math.cos(p1[2]), math.sin(p1[2])
    r = np.empty(3)
    r[0] = p1[0] + c * measured[0] - s * measured[1] - p2[0]
    r[1] = p1[1] + s * measured[0] + c * measured[1] - p2[1]
    angle = math.atan2(math.sin(p1[2] + measured[2]), math.cos(p1[2] + measured[2])) - p2[2]
    r[2] = math.atan2(math.sin(angle), math.cos(angle))
    return r


@numba.njit(cache=True)
def _tree(n: int, v1: np.ndarray, v2: np.ndarray, measured: np.ndarray, information: np.ndarray):
    """buildMST from node 0: breadth first over each node's edges in insertion order; a tree edge reached from
    its second node is reverted (revertEdgeInfo), so that every tree edge runs from parent to child."""
    count = v1.size
    degree = np.zeros(n + 1, np.int64)
    for k in range(count):
        degree[v1[k] + 1] += 1
        degree[v2[k] + 1] += 1
    start = np.cumsum(degree)
    adjacency = np.empty(2 * count, np.int64)
    filled = start[:-1].copy()
    for k in range(count):
        adjacency[filled[v1[k]]] = k
        filled[v1[k]] += 1
        adjacency[filled[v2[k]]] = k
        filled[v2[k]] += 1
    parent = np.full(n, -1, np.int64)
    level = np.zeros(n, np.int64)
    queue = np.empty(n, np.int64)
    queue[0], head, tail = 0, 0, 1
    while head < tail:
        v = queue[head]
        head += 1
        for j in range(start[v], start[v + 1]):
            k = adjacency[j]
            other = v2[k] if v1[k] == v else v1[k]
            if other != 0 and parent[other] == -1:
                if other == v1[k]:
                    r = _rotation(measured[k, 2])
                    information[k] = r.T @ information[k] @ r
                    c, s = math.cos(measured[k, 2]), math.sin(measured[k, 2])
                    x, y = measured[k, 0], measured[k, 1]
                    measured[k, 0], measured[k, 1], measured[k, 2] = -c * x - s * y, s * x - c * y, -measured[k, 2]
                    v1[k], v2[k] = v2[k], v1[k]
                parent[other] = v
                level[other] = level[v] + 1
                queue[tail] = other
                tail += 1
    return parent, level


@numba.njit(cache=True)
def _top(v1: int, v2: int, parent: np.ndarray, level: np.ndarray):
    """fillEdgeInfo: the path's highest node and its length in tree edges."""
    steps = 0
    while v1 != v2:
        if level[v1] > level[v2]:
            v1, steps = parent[v1], steps + 1
        elif level[v2] > level[v1]:
            v2, steps = parent[v2], steps + 1
        else:
            v1, v2, steps = parent[v1], parent[v2], steps + 2
    return v1, steps


@numba.njit(cache=True)
def _pose_from(v: int, top: int, parent: np.ndarray, parameters: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """getPose: the top's pose plus the parameters on the way up to it."""
    p = poses[top].copy()
    while v != top:
        p += parameters[v]
        v = parent[v]
    return p


@numba.njit(cache=True)
def _update_chain(v: int, top: int, parent: np.ndarray, parameters: np.ndarray, poses: np.ndarray) -> None:
    """updatePoseChain: the poses from below the top down to v, each its parent's plus its parameters."""
    chain = []
    while v != top:
        chain.append(v)
        v = parent[v]
    for i in range(len(chain) - 1, -1, -1):
        u = chain[i]
        poses[u] = poses[parent[u]] + parameters[u]


@numba.njit(cache=True)
def _weights(information: np.ndarray, theta: float) -> np.ndarray:
    r = _rotation(theta)
    return r @ information @ r.T


@numba.njit(cache=True)
def _error(v1, v2, measured, information, poses) -> float:
    total = 0.0
    for k in range(v1.size):
        r = _residual(poses[v1[k]], measured[k], poses[v2[k]])
        total += r @ (_weights(information[k], poses[v1[k], 2]) @ r)
    return total


@numba.njit(cache=True)
def _optimise(initial, edges, measured, information, iterations, epsilon):
    n = initial.shape[0]
    v1, v2 = edges[:, 0].copy(), edges[:, 1].copy()
    measured, information = measured.copy(), information.copy()
    parent, level = _tree(n, v1, v2, measured, information)
    count = v1.size
    top, length = np.empty(count, np.int64), np.empty(count, np.int64)
    for k in range(count):
        top[k], length[k] = _top(v1[k], v2[k], parent, level)
    order = np.argsort(level[top] * n * n + v1 * n + v2, kind="mergesort")  # sortEdges: by the top's level
    poses = initial.copy()
    parameters = np.zeros((n, 3))
    for v in range(n):  # initializeTreeParameters
        if parent[v] >= 0:
            parameters[v] = poses[v] - poses[parent[v]]
    preconditioner = np.zeros((n, 3))
    gamma = np.full(3, np.inf)
    for k in order:  # computePreconditioner
        w = _weights(information[k], measured[k, 2])
        for side in (v1[k], v2[k]):
            v = side
            while v != top[k]:
                for i in range(3):
                    preconditioner[v, i] += w[i, i]
                    gamma[i] = min(gamma[i], w[i, i])
                v = parent[v]
    last = 0.0
    for iteration in range(iterations):
        step = iteration + 2  # propagateErrors counts from 2: `iteration` starts at 1 and is raised first
        for k in order:
            t = top[k]
            p1 = _pose_from(v1[k], t, parent, parameters, poses)
            p2 = _pose_from(v2[k], t, parent, parameters, poses)
            r = _residual(p1, measured[k], p2)
            d = 2.0 * (_weights(information[k], p1[2]) @ r)
            total = np.zeros(3)
            for side in (v1[k], v2[k]):
                v = side
                while v != t:
                    total += 1.0 / preconditioner[v]
                    v = parent[v]
            beta = length[k] * d / (gamma * step)
            for i in range(3):
                if abs(beta[i]) > abs(r[i]):
                    beta[i] = r[i]
            for side, sign in ((v1[k], -1.0), (v2[k], 1.0)):
                v = side
                while v != t:
                    parameters[v] += sign * beta / (preconditioner[v] * total)
                    v = parent[v]
            _update_chain(v1[k], t, parent, parameters, poses)
            _update_chain(v2[k], t, parent, parameters, poses)
        error = _error(v1, v2, measured, information, poses)  # OptimizerTORO.cpp's early stop
        if iteration > 0 and 0.0 <= last - error < epsilon:
            break
        if iteration == 0 and error < epsilon:
            break
        last = error
    return poses
