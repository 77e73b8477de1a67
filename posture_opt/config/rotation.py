"""The one rotation convention of every file a user writes: X-Y-Z Euler angles in degrees.

A frame's orientation is written ``euler_xyz_deg: [a, b, c]`` (problem files' contact targets,
robot files' and URDF wrappers' contact frames), and the body pose's ``Rx``, ``Ry``, ``Rz`` are
the same three angles (the paper's eq. 1):

    R = Rx(a) Ry(b) Rz(c)

that is, turn about x, then about the new y, then about the new z (intrinsic X-Y-Z; scipy's
``Rotation.from_euler("XYZ", [a, b, c], degrees=True)``). URDF's ``rpy`` is another convention,
the same three turns about the fixed axes, ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (scipy's
lowercase ``"xyz"``): a rotation about more than one axis has other numbers in the two. The key
was once ``rpy_deg``, a name that reads as URDF's rpy; a file that still says ``rpy_deg`` is told
to rename it (the numbers stay as they are). ``posture-opt targets`` prints frames in this
convention, ready to paste.
"""

from __future__ import annotations

from pydantic import field_validator

from .quantities import Angle_deg, vec3
from .validation import Strict

RENAMED = ("euler_xyz_deg (renamed from rpy_deg, same numbers: X-Y-Z Euler angles in deg, R = Rx(a) Ry(b) Rz(c); "
           "not URDF's rpy, R = Rz Ry Rx)")


class EulerXYZ(Strict):
    """A frame's orientation, ``euler_xyz_deg`` (module docstring); ``rpy_deg`` is refused by name."""

    euler_xyz_deg: vec3(Angle_deg) = (0.0, 0.0, 0.0)
    rpy_deg: object = None  # the old key: only to say what it became

    @field_validator("rpy_deg")
    @classmethod
    def _renamed(cls, v):
        raise ValueError(f"{RENAMED} (found rpy_deg: {v})")
