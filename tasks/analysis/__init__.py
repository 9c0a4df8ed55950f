"""Measures of simulated trials, pure functions of arrays (trials, time, ...): positional
variance along the path and the modulation index (:mod:`.trajectory`), submovement
decomposition and movement durations (:mod:`.submovements`), lateral deviation, end-point
scatter and peak speed of a reach (:mod:`.reach_metrics`)."""
