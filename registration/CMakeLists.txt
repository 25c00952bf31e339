# Extrema correspondences (paper §2.2-2.3) and gradient-flow posing (paper §3.2-3.4).
