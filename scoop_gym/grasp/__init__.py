"""Grasp analysis: grasp matrix and quasi-static quality indices (GII, Ferrari–Canny)."""

from scoop_gym.grasp.quality import (
    QUALITY_METRICS,
    contact_wrenches,
    ferrari_canny,
    gii,
    grasp_matrix,
    grasp_quality,
    min_singular_value,
)

__all__ = [
    "QUALITY_METRICS",
    "contact_wrenches",
    "ferrari_canny",
    "gii",
    "grasp_matrix",
    "grasp_quality",
    "min_singular_value",
]
