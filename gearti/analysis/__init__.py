"""Analysis of ensemble records: periods, n-p-q labels, motion classes,
attractors deduplicated across initial conditions. Pure numpy."""
from .periods import (MOTION_CODES, MOTION_NAMES, classify, detect_period, find_attractors, npq_counts,
                      npq_label)

__all__ = ["MOTION_CODES", "MOTION_NAMES", "classify", "detect_period", "find_attractors", "npq_counts",
           "npq_label"]
