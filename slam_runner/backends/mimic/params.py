"""The RTAB-Map parameters the mimic understands, by their RTAB-Map names, typed.

Their defaults are the demo launch's values (backends.launch), the same text real RTAB-Map is given, read
here rather than written twice. A parameter space may name and vary any of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from slam_runner.backends.launch import DEMO_TURTLEBOT_MAPPING


def _launch_value(rtabmap_name: str, kind: type) -> float | int | bool:
    text = DEMO_TURTLEBOT_MAPPING[rtabmap_name]
    return text == "true" if kind is bool else kind(text)


def _param(rtabmap_name: str, kind: type):
    """A field that knows its RTAB-Map name, its default the launch's value (so neither table can drift)."""
    return field(default=_launch_value(rtabmap_name, kind), metadata={"rtabmap": rtabmap_name})


def _rtabmap_default(rtabmap_name: str, value: float | int | bool):
    """A field the launch leaves at RTAB-Map 0.23.8's own default (corelib/include/rtabmap/core/Parameters.h),
    which real RTAB-Map therefore runs with too."""
    return field(default=value, metadata={"rtabmap": rtabmap_name})


@dataclass(frozen=True)
class RtabmapParams:
    rehearsal_similarity: float = _param("Mem/RehearsalSimilarity", float)
    kp_max_depth: float = _param("Kp/MaxDepth", float)
    vis_min_inliers: int = _param("Vis/MinInliers", int)
    kp_max_features: int = _param("Kp/MaxFeatures", int)
    vis_max_features: int = _param("Vis/MaxFeatures", int)
    kp_bad_sign_ratio: float = _param("Kp/BadSignRatio", float)
    stm_size: int = _param("Mem/STMSize", int)
    loop_thr: float = _param("Rtabmap/LoopThr", float)
    linear_update: float = _param("RGBD/LinearUpdate", float)
    angular_update: float = _param("RGBD/AngularUpdate", float)
    proximity_by_space: bool = _param("RGBD/ProximityBySpace", bool)
    proximity_radius: float = _param("RGBD/ProximityPathFilteringRadius", float)
    local_radius: float = _param("RGBD/LocalRadius", float)
    proximity_max_paths: int = _param("RGBD/ProximityMaxPaths", int)
    proximity_angle_deg: float = _param("RGBD/ProximityAngle", float)
    proximity_max_graph_depth: int = _rtabmap_default("RGBD/ProximityMaxGraphDepth", 50)
    optimize_max_error: float = _param("RGBD/OptimizeMaxError", float)
    optimizer_iterations: int = _param("Optimizer/Iterations", int)
    pnp_reproj_error: float = _param("Vis/PnPReprojError", float)
    vis_iterations: int = _param("Vis/Iterations", int)
    grid_cell_size: float = _param("Grid/CellSize", float)

    @classmethod
    def from_names(cls, params: dict[str, float | int | bool]) -> RtabmapParams:
        """From RTAB-Map names; unknown names are an error naming them and the known ones."""
        unknown = sorted(set(params) - set(NAMES))
        if unknown:
            raise ValueError(f"unknown RTAB-Map parameter(s) {', '.join(unknown)}; known: {', '.join(NAMES)}")
        values = {}
        for name, value in params.items():
            attr, kind = NAMES[name]
            values[attr] = kind(round(value)) if kind is int else kind(value)
        return cls(**values)


_TYPES = {"float": float, "int": int, "bool": bool}
NAMES: dict[str, tuple[str, type]] = {f.metadata["rtabmap"]: (f.name, _TYPES[f.type]) for f in fields(RtabmapParams)}
"""RTAB-Map name → (field, type): every parameter the mimic understands."""
