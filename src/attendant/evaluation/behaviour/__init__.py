"""Behaviour evaluation: the waiting position solved over a scenario, the follow rule against an ideal robot, timing."""
