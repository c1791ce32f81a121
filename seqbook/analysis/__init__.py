"""Analysis helpers shared by the chapters (numpy and scipy only).

- :mod:`~seqbook.analysis.clustering`: silhouette of a labelling (initial states / PB by task)
  and the purity of assignments (dominant gate per primitive);
- :mod:`~seqbook.analysis.components`: principal components of unit activity;
- :mod:`~seqbook.analysis.probes`: linear probes with held-out accuracy (logistic, ridge) and
  a ridge regression probe;
- :mod:`~seqbook.analysis.timescales`: autocorrelation and autocorrelation times of units;
- :mod:`~seqbook.analysis.periodicity`: period of a symbol sequence and the share it explains;
- :mod:`~seqbook.analysis.templates`: arc-length resampling and nearest-template classification
  of shapes (written digits, LASA handwriting);
- :mod:`~seqbook.analysis.segments`: per-step labels as ``(start, stop, label)`` segments.
"""

from seqbook.analysis.clustering import Purity, purity, silhouette_samples, silhouette_score
from seqbook.analysis.components import PCA, pca
from seqbook.analysis.periodicity import Periodicity, find_period, is_periodic
from seqbook.analysis.probes import (
    LinearProbe,
    ProbeResult,
    RegressionProbeResult,
    probe,
    regression_probe,
    stratified_folds,
    stratified_split,
)
from seqbook.analysis.segments import label_runs
from seqbook.analysis.templates import (
    TemplateClassifier,
    normalize,
    pairwise_shape_distances,
    resample,
    resample_all,
    shape_distance,
)
from seqbook.analysis.timescales import autocorrelation, autocorrelation_time, timescale_ratio

__all__ = [
    "PCA",
    "LinearProbe",
    "Periodicity",
    "ProbeResult",
    "Purity",
    "RegressionProbeResult",
    "TemplateClassifier",
    "autocorrelation",
    "autocorrelation_time",
    "find_period",
    "is_periodic",
    "label_runs",
    "normalize",
    "pairwise_shape_distances",
    "pca",
    "probe",
    "purity",
    "regression_probe",
    "resample",
    "resample_all",
    "shape_distance",
    "silhouette_samples",
    "silhouette_score",
    "stratified_folds",
    "stratified_split",
    "timescale_ratio",
]
