"""The evaluation layer: datasets, training, metrics and benchmarks of each stage.

It sits above the stages, the simulator and the composed system, and below the experiments,
io and the commands; nothing below it imports it (docs/architecture.md).
"""
