# Scan simulator and poseable default template (ground truth for tests and benchmarks).
