"""Tracking datasets (simulated and recorded), CLEAR-MOT scores and the tracker benchmarks."""
