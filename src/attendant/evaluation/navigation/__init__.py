"""Navigation evaluation: localisation runs and the planner benchmark against peers."""
