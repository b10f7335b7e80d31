"""Recognition datasets: simulated sit and pass-by scenes, episodes and windows."""
