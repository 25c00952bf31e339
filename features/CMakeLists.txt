# GPSEstimation: squeezed spectral embedding (paper §2.1).
