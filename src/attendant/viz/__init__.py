"""Figures: top-down views of episodes, trajectories with contacts, score maps, outcome bars (matplotlib, Agg backend)."""
