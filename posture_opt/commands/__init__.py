"""Sub-commands of the CLI; each module has ``register(subparsers)`` setting ``func``."""

from . import evaluate, solve, statics, trajectory, validate

COMMANDS = [evaluate, validate, solve, trajectory, statics]
