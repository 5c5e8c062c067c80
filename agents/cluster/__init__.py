"""Clustering of designed scoops into a small printable catalog (GMM with BIC, SPEC §2).

``cluster_designs`` fits the mixtures to a design matrix; ``run_cluster`` turns a design run folder
(``RUN/designs.jsonl``) into ``RUN/catalog/`` (catalog JSON, STLs, figures, table). Needs scikit-learn
(the ``learn`` extra).
"""

from .gmm import (
    COVARIANCE_TYPES,
    ClusterResult,
    cluster_designs,
    max_components,
    result_designs,
    scoop_names,
)
from .run import ClusterRun, DesignRows, format_table, read_designs, run_cluster

__all__ = [
    "COVARIANCE_TYPES",
    "ClusterResult",
    "ClusterRun",
    "DesignRows",
    "cluster_designs",
    "format_table",
    "max_components",
    "read_designs",
    "result_designs",
    "run_cluster",
    "scoop_names",
]
