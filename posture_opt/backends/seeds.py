"""One seed rule for every backend: any Python int, taken modulo 2^32.

A seed s (negative, zero, positive, any size) seeds a backend's generators with
``seed_state(s) = s mod 2^32`` in [0, 2^32) (Python's ``%``: -1 -> 4294967295). So seeds
0 .. 2^32 - 1 are used as given, a negative seed is as valid as a positive one, and s and
s + 2^32 give the same run (the seeds are 32-bit). numpy's ``default_rng`` refuses negative
ints and Python's ``random.seed`` takes |s| (so there -1 and 1 would coincide): both get
``seed_state(s)`` instead. A Result keeps the seed as given.
"""

from __future__ import annotations

SEED_MODULUS = 2**32


def seed_state(seed: int) -> int:
    """The non-negative 32-bit seed the generators get: seed mod 2^32."""
    return int(seed) % SEED_MODULUS


def draw_seed() -> int:
    """A fresh seed for a run given none (run_profile records it in the Result)."""
    import secrets

    return secrets.randbelow(SEED_MODULUS)


def as_seed(seed) -> int:
    """A seed given by a caller as an int (a numpy integer too); an InputError for anything else
    (a bool, a float, a string)."""
    import numbers

    from ..errors import InputError

    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise InputError("seed", "", "an integer (or None: one is drawn and recorded)", repr(seed)[:60])
    return int(seed)
