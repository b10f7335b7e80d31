"""Leg-detector datasets (labelled clusters), training, detection and orientation scores, timing."""
