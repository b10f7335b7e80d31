"""Command-line commands, one module per command family.

Each module defines ``COMMANDS``: a list of :class:`attendant.commands.common.Command`. The
command line finds every module of this package, so a stage adds a command by adding
a module here and nothing else.
"""
