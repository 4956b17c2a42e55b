"""RTAB-Map parameters the simulated back-end understands, by their RTAB-Map names.

Defaults are rtabmap_ros demo_turtlebot_mapping.launch's (the thesis's "defaults"), falling back to the core
library's where the launch sets nothing. A parameter space may name and vary any of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields


def _param(rtabmap_name: str, default: float | int | bool):
    """A field that knows its RTAB-Map name, so the name table below cannot drift from the fields."""
    return field(default=default, metadata={"rtabmap": rtabmap_name})


@dataclass(frozen=True)
class RtabmapParams:
    rehearsal_similarity: float = _param("Mem/RehearsalSimilarity", 0.30)
    kp_max_depth: float = _param("Kp/MaxDepth", 4.0)
    vis_min_inliers: int = _param("Vis/MinInliers", 15)
    kp_max_features: int = _param("Kp/MaxFeatures", 500)
    vis_max_features: int = _param("Vis/MaxFeatures", 1000)
    kp_bad_sign_ratio: float = _param("Kp/BadSignRatio", 0.5)
    stm_size: int = _param("Mem/STMSize", 10)
    loop_thr: float = _param("Rtabmap/LoopThr", 0.11)
    linear_update: float = _param("RGBD/LinearUpdate", 0.1)
    angular_update: float = _param("RGBD/AngularUpdate", 0.1)
    proximity_by_space: bool = _param("RGBD/ProximityBySpace", True)
    proximity_radius: float = _param("RGBD/ProximityPathFilteringRadius", 1.0)
    local_radius: float = _param("RGBD/LocalRadius", 10.0)
    proximity_max_paths: int = _param("RGBD/ProximityMaxPaths", 3)
    proximity_angle_deg: float = _param("RGBD/ProximityAngle", 45.0)
    optimize_max_error: float = _param("RGBD/OptimizeMaxError", 3.0)
    pnp_reproj_error: float = _param("Vis/PnPReprojError", 2.0)
    vis_iterations: int = _param("Vis/Iterations", 300)
    grid_cell_size: float = _param("Grid/CellSize", 0.05)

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
"""RTAB-Map name → (field, type)."""
