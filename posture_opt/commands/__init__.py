"""Sub-commands of the CLI; each module has ``register(subparsers)`` setting ``func``."""

from . import (compare, evaluate, export_urdf, inspect, render, reproduce, solve, statics, sweep, targets, trajectory,
               validate)

COMMANDS = [evaluate, validate, solve, compare, reproduce, render, trajectory, statics, sweep, export_urdf, inspect,
            targets]
