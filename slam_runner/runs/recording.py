"""A recording of the 1 Hz frame stream (sensors.frame), one that travels between machines.

A recording is the simulated analogue of the thesis's setup-1 database: the frames of one exploration run made
with the default parameters, replayed through the back-end per candidate as rtabmap-reprocess does. It holds
all observed features with their depths, so each candidate's Kp/MaxDepth re-filters them.
"""

from __future__ import annotations

import base64
import io
from functools import cached_property

import numpy as np
from pydantic import BaseModel, ConfigDict

from slam_runner.sensors.features import Observation
from slam_runner.sensors.frame import Frame


class Recording(BaseModel):
    """A serialisable frame stream: `data` is a base64 npz, so the model is plain JSON for an rq job."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    world: str
    odometry: str
    seed: int
    frames: int
    data: str

    @classmethod
    def from_frames(cls, frames: list[Frame], *, world: str, odometry: str, seed: int) -> Recording:
        counts = np.array([f.observation.word.size for f in frames], dtype=np.int64)
        arrays = {
            "t_s": np.array([f.t_s for f in frames]),
            "odom": np.array([f.odom for f in frames]),
            "truth": np.array([f.truth for f in frames]),
            "ranges": np.array([f.ranges for f in frames], dtype=np.float32),
            "counts": counts,
            "word": np.concatenate([f.observation.word for f in frames]),
            "uv": np.concatenate([f.observation.uv for f in frames]),
            "xyz": np.concatenate([f.observation.xyz for f in frames]),
            "depth": np.concatenate([f.observation.depth for f in frames]),
            "response": np.concatenate([f.observation.response for f in frames]),
        }
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)
        return cls(
            world=world,
            odometry=odometry,
            seed=seed,
            frames=len(frames),
            data=base64.b64encode(buffer.getvalue()).decode("ascii"),
        )

    def to_frames(self) -> list[Frame]:
        """The frames, decoded once per recording (every candidate of setup 1 replays the same ones); their
        arrays are read-only, so no back-end can change what the next replay sees."""
        return self._frames

    @cached_property
    def _frames(self) -> list[Frame]:
        with np.load(io.BytesIO(base64.b64decode(self.data))) as z:
            a = {k: z[k] for k in z.files}
        for array in a.values():
            array.flags.writeable = False
        bounds = np.concatenate([[0], np.cumsum(a["counts"])])
        frames = []
        for i in range(self.frames):
            lo, hi = bounds[i], bounds[i + 1]
            observation = Observation(
                word=a["word"][lo:hi],
                uv=a["uv"][lo:hi],
                xyz=a["xyz"][lo:hi],
                depth=a["depth"][lo:hi],
                response=a["response"][lo:hi],
            )
            frames.append(
                Frame(
                    t_s=float(a["t_s"][i]),
                    odom=a["odom"][i],
                    truth=a["truth"][i],
                    ranges=a["ranges"][i],
                    observation=observation,
                )
            )
        return frames
