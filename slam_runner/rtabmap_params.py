"""RTAB-Map parameters the simulated back-end understands, by their RTAB-Map names.

Defaults are rtabmap_ros demo_turtlebot_mapping.launch's (the thesis's "defaults"), falling back to the core
library's where the launch sets nothing. A parameter space may name and vary any of them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

# RTAB-Map name -> (field, type)
NAMES: dict[str, tuple[str, type]] = {
    "Mem/RehearsalSimilarity": ("rehearsal_similarity", float),
    "Kp/MaxDepth": ("kp_max_depth", float),
    "Vis/MinInliers": ("vis_min_inliers", int),
    "Kp/MaxFeatures": ("kp_max_features", int),
    "Vis/MaxFeatures": ("vis_max_features", int),
    "Kp/BadSignRatio": ("kp_bad_sign_ratio", float),
    "Mem/STMSize": ("stm_size", int),
    "Rtabmap/LoopThr": ("loop_thr", float),
    "RGBD/LinearUpdate": ("linear_update", float),
    "RGBD/AngularUpdate": ("angular_update", float),
    "RGBD/ProximityBySpace": ("proximity_by_space", bool),
    "RGBD/ProximityPathFilteringRadius": ("proximity_radius", float),
    "RGBD/ProximityAngle": ("proximity_angle_deg", float),
    "RGBD/OptimizeMaxError": ("optimize_max_error", float),
    "Vis/PnPReprojError": ("pnp_reproj_error", float),
    "Vis/Iterations": ("vis_iterations", int),
    "Grid/CellSize": ("grid_cell_size", float),
}


@dataclass(frozen=True)
class RtabmapParams:
    rehearsal_similarity: float = 0.30
    kp_max_depth: float = 4.0
    vis_min_inliers: int = 15
    kp_max_features: int = 500
    vis_max_features: int = 1000
    kp_bad_sign_ratio: float = 0.5
    stm_size: int = 10
    loop_thr: float = 0.11
    linear_update: float = 0.1
    angular_update: float = 0.1
    proximity_by_space: bool = True
    proximity_radius: float = 1.0
    proximity_angle_deg: float = 45.0
    optimize_max_error: float = 3.0
    pnp_reproj_error: float = 2.0
    vis_iterations: int = 300
    grid_cell_size: float = 0.05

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

    def to_names(self) -> dict[str, float | int | bool]:
        by_attr = {attr: name for name, (attr, _) in NAMES.items()}
        return {by_attr[f.name]: getattr(self, f.name) for f in fields(self)}
