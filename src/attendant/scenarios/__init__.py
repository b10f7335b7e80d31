"""Generated scenarios: families of rooms, seats and people's scripts, with train / validation / test seeds.

A family (:mod:`attendant.scenarios.families`) is a pure function of a seed to a scenario:
a map drawn at 0.05 m per cell (:mod:`~attendant.scenarios.rooms`), registered seats, the
robot's start and every person's script (:mod:`~attendant.scenarios.scripts`). A draw that
cannot be made valid (:mod:`~attendant.scenarios.checks`) is drawn again from the next
sub-seed. :mod:`~attendant.scenarios.generate` writes ordinary scenario YAML files and
their ``map_server`` maps, which :func:`attendant.world.scenario.load_scenario` reads
unchanged. See ``docs/families.md``.
"""
