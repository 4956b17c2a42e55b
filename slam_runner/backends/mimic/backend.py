"""A back-end that follows RTAB-Map 0.23.8's per-frame control flow (Rtabmap::process), as the real back-end
runs it, for the parameters it names (params.RtabmapParams).

Per 1 Hz frame (the design notes' simulator chapter, §1 and §4.5, trace each step to RTAB-Map's source):
1. Signature: features within Kp/MaxDepth (0 = no limit), strongest first; the top Vis/MaxFeatures are the
   node's keypoints (RTAB-Map 0.23 keeps them all, the tf-idf's n_i and Keypoint/Current_frame/words) and the
   registration words, the top Kp/MaxFeatures of them the bag of words. Too few keypoints
   (< Kp/BadSignRatio × the mean) makes a bad signature: no rehearsal, no detection.
2. Rehearsal: similarity with the previous node ≥ Mem/RehearsalSimilarity merges a frame that has not moved
   (≤ RGBD/LinearUpdate, ≤ RGBD/AngularUpdate) into that node, which then runs detection again; a moving
   frame only changes weights (unused: memory management is off). An unmerged frame that has not moved is a
   small displacement: it runs detection only while the previous node has no loop closure, and is kept only
   if a closure is found.
3. Loop hypothesis: tf-idf likelihood over working memory (all but the last Mem/STMSize nodes), RTAB-Map's
   likelihood adjustment, a Bayes filter with a virtual "new place" hypothesis; the likeliest node is the
   hypothesis when all loop hypotheses together, 1 − P(new place), reach Rtabmap/LoopThr (0.23.8's rule).
4. Proximity by space, before the hypothesis is registered: up to RGBD/ProximityMaxPaths paths of
   working-memory nodes within RGBD/LocalRadius and RGBD/ProximityMaxGraphDepth, one node per path within 1 m
   and 45° and not yet linked, registered without a guess. A closure on the hypothesis is the global one; any
   closure while the hypothesis is within the radius suppresses its own registration.
5. Otherwise the hypothesis is registered (the Vis/MinInliers gate). Accepted registrations become stiff loop
   links, kept only if the optimised graph passes OptimizeMaxError.
"""

from __future__ import annotations

import math

import numpy as np

from slam_runner.backends.base import BackendResult, Closure, ClosureKind
from slam_runner.backends.mimic.likelihood import adjusted_likelihood, loop_hypothesis, predict
from slam_runner.backends.mimic.live_map import ScanLiveMap
from slam_runner.backends.mimic.params import RtabmapParams
from slam_runner.backends.mimic.posegraph import Link, PoseGraph
from slam_runner.backends.mimic.records import BackendStats, ClosureAttempt, Node, Signature
from slam_runner.backends.mimic.registration import Registration, RegistrationSet, register
from slam_runner.maps.grid import MIN_HALF_SIZE_M, assemble, canvas_half_size, local_grid_counts
from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.se2 import between, compose, inverse
from slam_runner.sensors.frame import Frame
from slam_runner.sensors.platform import CAMERA_OFFSET_X_M, CameraModel
from slam_runner.sensors.scan import SCAN_BEAMS
from slam_runner.truth.closures import judge_closure

CAMERA_IN_BASE = np.array([CAMERA_OFFSET_X_M, 0.0, 0.0])


class RtabmapMimic:
    """The mimic as a back-end (backends.base.Backend): RANSAC's randomness from `rng`, the live map on a canvas
    of ±`live_half_size_m`. `cache_reference`: every run replays the same frames (setup 1), so the reference map
    of their scans at the true poses is assembled once and shared."""

    wants_images = False
    wants_mimic_inputs = True

    def __init__(
        self,
        params: RtabmapParams,
        camera: CameraModel,
        rng: np.random.Generator,
        *,
        live_half_size_m: float = MIN_HALF_SIZE_M,
        cache_reference: bool = False,
    ) -> None:
        self.params = params
        self.camera = camera
        self.rng = rng
        self.bearings = camera.beam_bearings(SCAN_BEAMS)
        self.cache_reference = cache_reference
        self.live_map = ScanLiveMap(self.bearings, live_half_size_m, CAMERA_OFFSET_X_M)
        self._scans: list[np.ndarray] = []  # per node, its scan (the live map's input)
        self.graph = PoseGraph(optimize_max_error=params.optimize_max_error, iterations=params.optimizer_iterations)
        self.nodes: list[Node] = []
        self.stats = BackendStats()
        self.version = 0  # bumps whenever optimised poses move (the live map must be rebuilt)
        # the inverted index: every good node's distinct words, and whose they are
        self._index_word = np.zeros(0, dtype=np.int64)
        self._index_node = np.zeros(0, dtype=np.int64)
        self._document_frequency = np.zeros(0, dtype=np.int64)  # per word id: the indexed nodes that have it
        self._posterior: dict[int, float] = {}
        self._likelihood: dict[int, float] = {}  # the last frame's adjusted likelihood per node (proximity's order)
        self._virtual_posterior = 1.0
        self._highest_hypothesis = 0.0  # the last frame's 1 − P(new place) (RTAB-Map's Loop/Highest_hypothesis_value)
        self._good_keypoint_total = 0
        self._good_nodes = 0

    # --- the per-frame flow ----------------------------------------------------------------------------

    def process(self, frame: Frame) -> None:
        self.stats.frames += 1
        signature = self._signature(frame)
        self.stats.keypoints += signature.keypoints
        if signature.bad:
            self.stats.bad_signatures += 1
        if not self.nodes:
            self._add_node(frame, signature)
            return
        last = self.nodes[-1]
        delta = between(last.odom, frame.odom)
        moving = bool(
            abs(delta[0]) > self.params.linear_update
            or abs(delta[1]) > self.params.linear_update
            or abs(delta[2]) > self.params.angular_update
        )
        if self._rehearses(signature, last):
            last.weight += 1
            if not moving:  # merged: the frame goes, the old node runs detection again
                self.stats.rehearsal_merged += 1
                self._detect(frame, signature, last, offset=inverse(delta))
                return
        if not moving:
            found = not last.linked and not signature.bad and self._detect_small_displacement(frame, signature)
            if not found:
                self.stats.small_displacement_dropped += 1
            return
        node = self._add_node(frame, signature)
        if not signature.bad:
            self._detect(frame, signature, node, offset=np.zeros(3))

    def estimate(self, odom: np.ndarray) -> np.ndarray:
        """The map-frame pose of the robot at odometry reading `odom`: the last node's optimised pose plus
        the odometry since (what /map → base_link gives the navigation stack)."""
        if not self.nodes:
            return np.asarray(odom, dtype=float)
        last = self.nodes[-1]
        return compose(self.graph.pose(last.id), between(last.odom, odom))

    @property
    def poses(self) -> np.ndarray:
        return self.graph.poses

    def live_window(self) -> OccupancyMap:
        return self.live_map.window(self.graph.poses, self._scans, self.version)

    def finish(self) -> BackendResult:
        """The graph's nodes, the maps of their scans at the estimated and the true poses, and the counters."""
        cell = self.params.grid_cell_size
        estimated = self.poses
        truth = np.array([n.truth for n in self.nodes]).reshape(-1, 3)
        half = canvas_half_size(estimated, truth)
        offset = CAMERA_OFFSET_X_M
        estimated_map = assemble(estimated, self._scans, self.bearings, cell, half, sensor_x_m=offset)
        reference = assemble(
            truth, self._scans, self.bearings, cell, half, sensor_x_m=offset, reuse=self.cache_reference
        )
        attempts = self.stats.attempts
        accepted = [a for a in attempts if a.accepted]
        return BackendResult(
            node_ids=[n.id for n in self.nodes],
            estimated=estimated,
            truth=truth,
            estimated_map=estimated_map,
            reference_map=reference,
            local_grids=[local_grid_counts(self.bearings, r, cell, offset) for r in self._scans],
            closures=[closure_of(a) for a in accepted],
            closures_rejected=len(attempts) - len(accepted),
            stats=self._statistics(accepted),
        )

    def _statistics(self, accepted: list[ClosureAttempt]) -> dict[str, float | int | str]:
        s = self.stats
        return {
            "frames": s.frames,
            "nodes": len(self.nodes),
            "rehearsal_merged": s.rehearsal_merged,
            "small_displacement_dropped": s.small_displacement_dropped,
            "bad_signatures": s.bad_signatures,
            "words_per_frame": s.keypoints / max(s.frames, 1),
            "inliers_per_closure": float(np.median([a.inliers for a in accepted])) if accepted else 0.0,
            "registrations_failed": sum(not a.registered for a in s.attempts),
            "rejected_by_optimizer": sum(a.registered and not a.accepted for a in s.attempts),
        }

    # --- signatures and rehearsal -------------------------------------------------------------------------

    def _signature(self, frame: Frame) -> Signature:
        p, obs = self.params, frame.observation
        keep = obs.depth > 0
        if p.kp_max_depth > 0:
            keep &= obs.depth <= p.kp_max_depth
        idx = obs.strongest_first[keep[obs.strongest_first]]  # the kept features, strongest first
        bag = obs.word[idx[: p.kp_max_features]]
        words, counts = np.unique(bag, return_counts=True)
        reg_idx = idx[: p.vis_max_features]
        reg_words, first, reg_counts = np.unique(obs.word[reg_idx], return_index=True, return_counts=True)
        once = reg_counts == 1  # RTAB-Map drops words repeated within one image (uMultimapToMapUnique)
        chosen = reg_idx[first[once]]
        registration = RegistrationSet(word=reg_words[once], xyz=obs.xyz[chosen], uv=obs.uv[chosen])
        mean_keypoints = self._good_keypoint_total / self._good_nodes if self._good_nodes else 0.0
        bad = bag.size == 0 or reg_idx.size < p.kp_bad_sign_ratio * mean_keypoints
        return Signature(
            bow=words,
            single=words[counts == 1],
            size=int(bag.size),
            keypoints=int(reg_idx.size),
            registration=registration,
            bad=bool(bad),
        )

    def _rehearses(self, signature: Signature, last: Node) -> bool:
        if self.params.rehearsal_similarity >= 1.0 or signature.bad or last.signature.bad:
            return False
        pairs = np.intersect1d(signature.single, last.signature.single, assume_unique=True).size
        similarity = pairs / max(signature.size, last.signature.size, 1)
        return similarity >= self.params.rehearsal_similarity

    # --- memory -------------------------------------------------------------------------------------------

    def _add_node(self, frame: Frame, signature: Signature) -> Node:
        node = Node(
            id=len(self.nodes),
            t_s=frame.t_s,
            odom=np.asarray(frame.odom, float),
            truth=np.asarray(frame.truth, float),
            ranges=frame.ranges,
            signature=signature,
        )
        self._scans.append(frame.ranges)
        if self.nodes:
            prev = self.nodes[-1]
            delta = between(prev.odom, node.odom)
            link = self.graph.odometry_link(prev.id, node.id, delta)
            self.graph.add_node(node.id, link, self.graph.predict(prev.id, delta))
        else:
            self.graph.add_node(node.id, None, np.zeros(3))
        if not signature.bad:
            self._index_word = np.concatenate([self._index_word, signature.bow])
            self._index_node = np.concatenate([self._index_node, np.full(signature.bow.size, node.id)])
            self._count_document(signature.bow)
            self._good_keypoint_total += signature.keypoints
            self._good_nodes += 1
        self.nodes.append(node)
        return node

    def _count_document(self, words: np.ndarray) -> None:
        """One more indexed node has each of the distinct `words` (the idf's document frequency, kept as the
        index grows rather than counted again at every hypothesis)."""
        end = int(words.max()) + 1 if words.size else 0
        if end > self._document_frequency.size:
            grown = np.zeros(max(end, 2 * self._document_frequency.size), dtype=np.int64)
            grown[: self._document_frequency.size] = self._document_frequency
            self._document_frequency = grown
        self._document_frequency[words] += 1

    def _working_memory(self, exclude: int) -> list[Node]:
        """Nodes beyond the short-term memory: all but the last Mem/STMSize, and not `exclude`. Those with a
        bad signature are not hypotheses, but proximity by space goes by their poses all the same."""
        limit = len(self.nodes) - self.params.stm_size
        return [n for n in self.nodes[: max(limit, 0)] if n.id != exclude]

    # --- detection -----------------------------------------------------------------------------------------

    def _detect_small_displacement(self, frame: Frame, signature: Signature) -> bool:
        """A stationary frame is kept as a node only if a loop closure is found for it."""
        target_pose = self.estimate(frame.odom)
        found = self._candidates(frame, signature, target_pose, None)
        if not found:
            return False
        node = self._add_node(frame, signature)
        self._close(frame, found, node, np.zeros(3))
        return True

    def _detect(self, frame: Frame, signature: Signature, node: Node, offset: np.ndarray) -> None:
        """Loop closure and proximity detection for `signature`; links attach to `node`, which sits at
        `offset` from the frame (zero unless the frame was merged into an older node)."""
        found = self._candidates(frame, signature, self.estimate(frame.odom), node)
        if found:
            self._close(frame, found, node, offset)

    def _candidates(
        self, frame: Frame, signature: Signature, pose: np.ndarray, node: Node | None
    ) -> list[tuple[str, Node, Registration]]:
        """Rtabmap::process's order: the Bayes filter names a hypothesis; proximity by space registers its
        paths' nodes, a closure on the hypothesis counting as the global one, and any closure made while the
        hypothesis lies within RGBD/LocalRadius suppresses the global registration (`loopIdSuppressedByProximity`);
        otherwise the hypothesis is registered. `node` is the one the links attach to (None: the frame is a small
        displacement, not yet a node). Nodes it is already linked to are skipped (`signature->hasLink`)."""
        memory = self._working_memory(node.id if node else -1)
        if not memory:
            return []
        linked = node.linked if node else set()
        good = [n for n in memory if not n.signature.bad]
        hypothesis = self._loop_hypothesis(signature, good) if good else None
        found = []
        if self.params.proximity_by_space:
            for near in self._proximity_targets(memory, pose, self._reachable(node), linked):
                registration = self._register(near, signature)
                if registration.ok and np.hypot(*self._link_measure(registration)[:2]) > self.params.proximity_radius:
                    registration = Registration(None, registration.inliers, registration.matches, reason="too far")
                kind = "global" if near is hypothesis else "proximity"
                self._log_failure(kind, near, registration, frame, node)
                if registration.ok:
                    found.append((kind, near, registration))
        suppressed = bool(found) and hypothesis is not None and self._near(hypothesis, pose)
        if hypothesis is not None and not suppressed and hypothesis.id not in linked:
            registration = self._register(hypothesis, signature)
            self._log_failure("global", hypothesis, registration, frame, node)
            if registration.ok:
                found.append(("global", hypothesis, registration))
        return found

    def _near(self, old: Node, pose: np.ndarray) -> bool:
        """Within RGBD/LocalRadius of `pose` (RTAB-Map's nearestIds)."""
        x, y = self.graph.pose(old.id)[:2]
        return bool(np.hypot(x - pose[0], y - pose[1]) <= self.params.local_radius)

    def _reachable(self, node: Node | None) -> set[int] | None:
        """The nodes proximity may link `node` to by RGBD/ProximityMaxGraphDepth (None: any). A small
        displacement is not a node yet: RTAB-Map has added it beside the last node, one link further."""
        depth = self.params.proximity_max_graph_depth
        if depth <= 0:
            return None
        if node is None:
            return self.graph.within_depth(self.nodes[-1].id, depth - 1)
        return self.graph.within_depth(node.id, depth)

    def _loop_hypothesis(self, signature: Signature, memory: list[Node]) -> Node | None:
        """tf-idf likelihood, RTAB-Map's adjustment and a Bayes filter; the hypothesis as RTAB-Map 0.23.8
        accepts it (likelihood.loop_hypothesis)."""
        ids = np.array([n.id for n in memory])
        wanted = np.zeros(self._document_frequency.size, dtype=bool)
        wanted[signature.bow[signature.bow < wanted.size]] = True
        hit = wanted[self._index_word]  # the index entries of the signature's words (those some node has)
        if hit.any():
            hit_word = self._index_word[hit]
            idf = np.log10(len(self.nodes) / self._document_frequency[hit_word])
            per_node = np.bincount(self._index_node[hit], weights=idf, minlength=len(self.nodes))
            sizes = np.array([max(n.signature.keypoints, 1) for n in memory], dtype=float)
            score = per_node[ids] / sizes
        else:
            score = np.zeros(ids.size)
        likelihood, virtual_likelihood = adjusted_likelihood(score)
        self._likelihood = dict(zip(ids.tolist(), likelihood.tolist(), strict=True))
        prev = np.array([self._posterior.get(i, 0.0) for i in ids])
        predicted, predicted_virtual = predict(prev, self._virtual_posterior)
        posterior = likelihood * predicted
        virtual = virtual_likelihood * predicted_virtual
        total = posterior.sum() + virtual
        posterior, virtual = posterior / total, virtual / total
        self._posterior = dict(zip(ids.tolist(), posterior.tolist(), strict=True))
        self._virtual_posterior = virtual
        best, self._highest_hypothesis = loop_hypothesis(posterior, virtual, self.params.loop_thr)
        return None if best is None else memory[best]

    def _proximity_targets(
        self, memory: list[Node], pose: np.ndarray, reachable: set[int] | None, linked: set[int]
    ) -> list[Node]:
        """RTAB-Map's one-to-one proximity detection: working-memory nodes within RGBD/LocalRadius (and
        `reachable` through the graph), cut into paths (runs of consecutive nodes), the paths of highest
        likelihood (then most recent) first; per path its likeliest node (the nearest of equals) if it faces
        within RGBD/ProximityAngle, else the nearest that does. As Rtabmap.cpp counts them, a path whose node is
        already `linked` or beyond RGBD/ProximityPathFilteringRadius is passed over without using up one of the
        RGBD/ProximityMaxPaths."""
        p = self.params
        if reachable is not None:
            memory = [n for n in memory if n.id in reachable]
            if not memory:
                return []
        ids = np.array([n.id for n in memory])
        poses = self.graph.poses[ids]
        distance = np.hypot(poses[:, 0] - pose[0], poses[:, 1] - pose[1])
        facing = np.abs((poses[:, 2] - pose[2] + np.pi) % (2 * np.pi) - np.pi) <= math.radians(p.proximity_angle_deg)
        local = np.flatnonzero(distance <= p.local_radius)
        if local.size == 0:
            return []
        breaks = np.flatnonzero(np.diff(ids[local]) != 1) + 1
        ranked = []
        for path in np.split(local, breaks):
            likelihood = np.array([self._likelihood.get(int(i), 0.0) for i in ids[path]])
            tied = path[likelihood == likelihood.max()]
            best = tied[int(np.argmin(distance[tied]))]  # the likeliest, the nearest of equals
            ranked.append((float(likelihood.max()), int(ids[best]), path, best))
        ranked.sort(key=lambda r: (r[0], r[1]), reverse=True)
        targets: list[Node] = []
        for top_likelihood, _, path, best in ranked:
            if p.proximity_max_paths > 0 and len(targets) == p.proximity_max_paths:
                break
            candidates = path[facing[path]]
            if candidates.size == 0:
                continue
            nearest = candidates[int(np.argmin(distance[candidates]))]
            chosen = best if top_likelihood > 0 and facing[best] else nearest
            if memory[int(chosen)].id not in linked and distance[chosen] < p.proximity_radius:
                targets.append(memory[int(chosen)])
        return targets

    def _register(self, old: Node, signature: Signature) -> Registration:
        return register(
            old.signature.registration,
            signature.registration,
            min_inliers=self.params.vis_min_inliers,
            camera=self.camera,
            rng=self.rng,
            max_error_px=self.params.pnp_reproj_error,
            iterations=self.params.vis_iterations,
        )

    @staticmethod
    def _link_measure(registration: Registration) -> np.ndarray:
        """The new frame's base pose in the old node's base frame, from the camera-to-camera transform."""
        assert registration.transform is not None
        return compose(compose(CAMERA_IN_BASE, inverse(registration.transform)), inverse(CAMERA_IN_BASE))

    def _close(self, frame: Frame, found: list[tuple[str, Node, Registration]], node: Node, offset: np.ndarray) -> None:
        links, judged = [], []
        for _, old, registration in found:
            measured = compose(self._link_measure(registration), offset)
            links.append(
                Link(old.id, node.id, tuple(measured), registration.linear_variance, registration.angular_variance)
            )
            judged.append(judge_closure(measured, old.truth, node.truth))
        accepted = self.graph.try_closures(links)
        for (kind, old, registration), judgement in zip(found, judged, strict=True):
            evidence = {
                "Loop/Highest_hypothesis_value/": self._highest_hypothesis,
                "Loop/Visual_matches/": float(registration.matches),
                "Loop/Visual_inliers/": float(registration.inliers),
                "Loop/Optimization_max_error_ratio/": self.graph.last_error_ratio,
                "Loop/Optimization_max_ang_error_ratio/": self.graph.last_angular_error_ratio,
            }
            attempt = ClosureAttempt(
                frame.t_s, kind, old.id, node.id, registration.inliers, True, accepted, judgement.wrong, judgement,
                evidence,
            )  # fmt: skip
            self.stats.attempts.append(attempt)
        if accepted:
            for _, old, _ in found:  # a link belongs to both its nodes (RTAB-Map stores it on each signature)
                node.linked.add(old.id)
                old.linked.add(node.id)
            self.version += 1

    def _log_failure(self, kind: str, old: Node, registration: Registration, frame: Frame, to: Node | None) -> None:
        if not registration.ok:
            self.stats.attempts.append(
                ClosureAttempt(frame.t_s, kind, old.id, to.id if to else -1, registration.inliers, False, False, False)
            )


def closure_of(attempt: ClosureAttempt) -> Closure:
    """An accepted attempt as the seam's closure, with the figures RTAB-Map would have logged for it."""
    kind: ClosureKind = "global" if attempt.kind == "global" else "proximity"
    return Closure(attempt.source, attempt.to, kind, attempt.wrong, attempt.judgement, attempt.evidence)
