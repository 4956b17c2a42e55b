"""Parameter spaces: the named, bounded genes a study tunes.

A space is data (pydantic), so a study spec can carry any SLAM package's parameters, not only RTAB-Map's.
"""

from __future__ import annotations

import math
from typing import Literal, Self

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from ga.numbers import JsonFloat

ParamValue = float | int
Params = dict[str, ParamValue]


GENE_NAME_PATTERN = r"^[A-Za-z][A-Za-z0-9_]*(/[A-Za-z0-9][A-Za-z0-9_]*)*$"


class Gene(BaseModel):
    """One tunable parameter: a float or an int with inclusive bounds and the package's default."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    name: str = Field(max_length=64, pattern=GENE_NAME_PATTERN, examples=["Kp/MaxDepth"])
    """RTAB-Map's `Group/Name` (or a bare name, as gmapping's): letters, digits and underscores, starting with a
    letter, so a name can never become another option on a runner's command line (`--{name} value`)."""
    kind: Literal["float", "int"] = "float"
    """float: any value in [low, high]; int: whole numbers only (low, high and default too)."""
    low: JsonFloat = Field(ge=-1e12, le=1e12, examples=[0])
    """The smallest value a candidate may take."""
    high: JsonFloat = Field(ge=-1e12, le=1e12, examples=[10])
    """The largest value a candidate may take (at least `low`)."""
    default: JsonFloat = Field(ge=-1e12, le=1e12, examples=[4])
    """The package's default (within [low, high]): the baseline every study also evaluates."""

    @model_validator(mode="after")
    def _check_bounds(self) -> Self:
        if not self.low <= self.high:
            raise ValueError(f"gene {self.name!r}: low ({self.low}) must not exceed high ({self.high})")
        if not self.low <= self.default <= self.high:
            raise ValueError(f"gene {self.name!r}: default {self.default} lies outside [{self.low}, {self.high}]")
        if self.kind == "int":
            for label, value in (("low", self.low), ("high", self.high), ("default", self.default)):
                if value != math.floor(value):
                    raise ValueError(f"int gene {self.name!r}: {label} must be a whole number, got {value}")
        return self

    def draw(self, rng: np.random.Generator) -> ParamValue:
        """A value uniform over the bounds (ints inclusive of both ends), as thesis 6.2.3 mutates."""
        if self.kind == "int":
            return int(rng.integers(int(self.low), int(self.high), endpoint=True))
        return float(rng.uniform(self.low, self.high))

    def check(self, value: object) -> ParamValue:
        """The value as this gene's type, or a ValueError naming the gene."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"parameter {self.name!r}: expected a number, got {value!r}")
        if not math.isfinite(value) or not self.low <= value <= self.high:
            raise ValueError(f"parameter {self.name!r}: {value} lies outside [{self.low:g}, {self.high:g}]")
        if self.kind == "int":
            if value != math.floor(value):
                raise ValueError(f"parameter {self.name!r}: expected a whole number, got {value}")
            return int(value)
        return float(value)

    @property
    def default_value(self) -> ParamValue:
        return int(self.default) if self.kind == "int" else float(self.default)


class ParameterSpace(BaseModel):
    """An ordered list of genes with unique names."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    genes: list[Gene] = Field(min_length=1, max_length=64)
    """The parameters to tune, each with its range and default; names unique."""

    @model_validator(mode="after")
    def _unique_names(self) -> Self:
        names = [g.name for g in self.genes]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise ValueError(f"gene names must be unique; repeated: {', '.join(repeated)}")
        return self

    @classmethod
    def preset(cls, name: str) -> ParameterSpace:
        try:
            return PRESETS[name]
        except KeyError:
            raise ValueError(f"unknown parameter-space preset {name!r}; known: {', '.join(PRESETS)}") from None

    @property
    def names(self) -> list[str]:
        return [g.name for g in self.genes]

    def gene(self, name: str) -> Gene:
        for g in self.genes:
            if g.name == name:
                return g
        raise KeyError(name)

    def defaults(self) -> Params:
        return {g.name: g.default_value for g in self.genes}

    def sample(self, rng: np.random.Generator) -> Params:
        return {g.name: g.draw(rng) for g in self.genes}

    def validate_params(self, params: dict[str, object], *, complete: bool = True) -> Params:
        """Typed, bounds-checked params; unknown names and (if `complete`) missing ones are errors."""
        unknown = sorted(set(params) - set(self.names))
        if unknown:
            raise ValueError(f"unknown parameter(s) {', '.join(unknown)}; this space has {', '.join(self.names)}")
        missing = [n for n in self.names if n not in params]
        if complete and missing:
            raise ValueError(f"missing parameter(s): {', '.join(missing)}")
        return {g.name: g.check(params[g.name]) for g in self.genes if g.name in params}


RTABMAP = ParameterSpace(
    genes=[
        Gene(name="Mem/RehearsalSimilarity", kind="float", low=0.0, high=1.0, default=0.3),
        Gene(name="Kp/MaxDepth", kind="float", low=0.0, high=10.0, default=4.0),
        Gene(name="Vis/MinInliers", kind="int", low=10, high=20, default=15),
    ]
)
"""The thesis's space (section 6.2), with the demo_turtlebot_mapping.launch values as defaults."""

GMAPPING = ParameterSpace(
    genes=[
        Gene(name="particles", kind="int", low=5, high=150, default=100),
        Gene(name="linearUpdate", kind="float", low=0.05, high=2.0, default=1.0),
        Gene(name="angularUpdate", kind="float", low=0.05, high=1.0, default=0.2),
        Gene(name="minimumScore", kind="float", low=0.0, high=300.0, default=50.0),
        Gene(name="srr", kind="float", low=0.01, high=0.5, default=0.1),
        Gene(name="srt", kind="float", low=0.01, high=0.5, default=0.2),
        Gene(name="str", kind="float", low=0.01, high=0.5, default=0.1),
        Gene(name="stt", kind="float", low=0.01, high=0.5, default=0.2),
        Gene(name="sigma", kind="float", low=0.01, high=0.2, default=0.05),
        Gene(name="lsigma", kind="float", low=0.02, high=0.2, default=0.075),
        Gene(name="ogain", kind="float", low=1.0, high=10.0, default=3.0),
        Gene(name="resampleThreshold", kind="float", low=0.1, high=1.0, default=0.5),
    ]
)
"""GMapping's parameters users tune (ROS wiki gmapping: the particle count, the update distances, the scan
matcher's score and noise, the odometry error model srr/srt/str/stt, resampling), defaults the TurtleBot3
launch's (turtlebot3_slam gmapping_params.yaml), ranges around slam_gmapping's documented values."""

RTABMAP_LIDAR = ParameterSpace(
    genes=[
        Gene(name="Icp/MaxCorrespondenceDistance", kind="float", low=0.01, high=0.5, default=0.05),
        Gene(name="Icp/VoxelSize", kind="float", low=0.0, high=0.2, default=0.05),
        Gene(name="Icp/CorrespondenceRatio", kind="float", low=0.01, high=0.9, default=0.1),
        Gene(name="RGBD/ProximityPathMaxNeighbors", kind="int", low=0, high=10, default=0),
        Gene(name="RGBD/LinearUpdate", kind="float", low=0.0, high=0.5, default=0.1),
        Gene(name="Grid/RangeMax", kind="float", low=1.0, high=5.0, default=5.0),
    ]
)
"""RTAB-Map on a LiDAR alone (the TurtleBot3's launch sets none of these): ICP's correspondence distance, voxel
size and accepted correspondence ratio (what decides a scan-to-scan link, and so every neighbour refinement and
proximity closure), one-to-many proximity over merged scans (0: off), the distance between nodes, the grid's
range. Defaults RTAB-Map 0.23.8's own (`mogaslam-rtabmap-bridge --parameters`); ranges around them within what
its parameter descriptions allow (0 voxel: none; ratio a fraction; the LDS-01 sees 3.5 m, so Grid/RangeMax
above that changes nothing)."""

RTABMAP_LOOP = ParameterSpace(
    genes=[
        Gene(name="Rtabmap/LoopThr", kind="float", low=0.01, high=0.6, default=0.11),
        Gene(name="RGBD/OptimizeMaxError", kind="float", low=0.0, high=10.0, default=3.0),
        Gene(name="Vis/MinInliers", kind="int", low=6, high=50, default=15),
        Gene(name="RGBD/ProximityMaxGraphDepth", kind="int", low=0, high=200, default=50),
        Gene(name="RGBD/ProximityPathMaxNeighbors", kind="int", low=0, high=10, default=0),
        Gene(name="Mem/RehearsalSimilarity", kind="float", low=0.0, high=1.0, default=0.3),
        Gene(name="Kp/MaxDepth", kind="float", low=0.0, high=10.0, default=4.0),
        Gene(name="Kp/MaxFeatures", kind="int", low=100, high=1500, default=500),
        Gene(name="Vis/MaxDepth", kind="float", low=0.0, high=10.0, default=0.0),
        Gene(name="Optimizer/Robust", kind="int", low=0, high=1, default=0),
        Gene(name="Grid/RangeMax", kind="float", low=0.0, high=8.0, default=0.0),
    ]
)
"""Loop-closure acceptance and drift on the TurtleBot2, the parameters users fight (introlab/rtabmap issues 387,
773, 1089, 1467; rtabmap_ros 821, 1323, 1362, 1371). Defaults: the demo launch's where it sets one
(backends.launch.DEMO_TURTLEBOT_MAPPING: LoopThr 0.11, OptimizeMaxError 3, MinInliers 15, PathMaxNeighbors 0,
RehearsalSimilarity 0.3, Kp/MaxDepth 4, Kp/MaxFeatures 500, Grid/RangeMax 0), else RTAB-Map 0.23.8's own
(corelib/include/rtabmap/core/Parameters.h: ProximityMaxGraphDepth 50, Vis/MaxDepth 0, Optimizer/Robust false).
Ranges from Parameters.h's descriptions: LoopThr is a posterior probability ("Loop closing threshold", the
Bayes filter's hypothesis in [0, 1]; above 0.6 hardly any closure is accepted); OptimizeMaxError a ratio of the
error to each link's standard deviation, 0 = disabled; MinInliers at least the 6 points a PnP estimate needs;
ProximityMaxGraphDepth and PathMaxNeighbors 0 = off; RehearsalSimilarity a similarity in [0, 1]; Kp/MaxDepth,
Vis/MaxDepth and Grid/RangeMax 0 = no limit, the Kinect seeing ~8 m at most; Kp/MaxFeatures 0 = unbounded, kept
bounded here (the vocabulary's cost grows with it). Optimizer/Robust (0/1) switches Vertigo's robust kernels,
which only g2o and GTSAM implement: with this build's TORO (g2o and GTSAM off) it changes no map — kept so
that a worker built with GTSAM tunes it."""

PRESETS: dict[str, ParameterSpace] = {
    "rtabmap": RTABMAP,
    "rtabmap-loop": RTABMAP_LOOP,
    "rtabmap-lidar": RTABMAP_LIDAR,
    "gmapping": GMAPPING,
}
