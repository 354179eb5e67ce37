r"""A fixed curved vane: a straight lead-in, a circular arc of turning angle β_v, a straight lead-out.

The film benchmark of a Pelton bucket without the bucket's three-dimensional cup: a jet arriving
tangentially along +x is turned by β_v along the concave side of the arc and leaves along
(cos β_v, sin β_v) (the theory of the turned jet is :mod:`analysis.vane`).

The wetted curve lies in the x–y plane: the lead-in from (−L_in, 0) to the origin, the arc of
radius R about (0, R) to the exit point R (sin β_v, 1 − cos β_v), the lead-out of length L_out
along the exit direction. The fluid is on the left of the curve walked from its start (above the
lead-in, inside the arc). In 3D the curve is extruded over the width W along z, centred on z = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh

from geometry.errors import DimensionError


@dataclass(frozen=True)
class CurvedVane:
    """A curved vane of constant radius.

    Parameters
    ----------
    radius : float
        Radius R of the wetted arc [m].
    turning_deg : float
        Turning angle β_v of the arc [deg], in (0, 180).
    lead_in : float
        Length of the straight wall before the arc [m].
    lead_out : float
        Length of the straight wall after the arc [m].
    width : float, optional
        Extent along z [m] (3D); None for a 2D vane.

    Examples
    --------
    >>> v = CurvedVane(radius=0.05, turning_deg=90.0, lead_in=0.02, lead_out=0.01)
    >>> v.exit_point.round(6).tolist(), v.exit_direction.round(6).tolist()
    ([0.05, 0.05], [0.0, 1.0])
    >>> round(v.wetted_length, 6)
    0.108540
    """

    radius: float
    turning_deg: float
    lead_in: float
    lead_out: float
    width: float | None = None

    def __post_init__(self):
        for name in ("radius", "lead_in", "lead_out"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0) or (name == "radius" and value == 0.0):
                raise DimensionError(f"vane {name} must be a finite length > 0 m (got {value})")
        if not 0.0 < self.turning_deg < 180.0:
            raise DimensionError(f"vane turning angle must lie in (0, 180) deg (got {self.turning_deg})")
        if self.width is not None and not (math.isfinite(self.width) and self.width > 0.0):
            raise DimensionError(f"vane width must be a finite length > 0 m (got {self.width})")

    @property
    def turning(self) -> float:
        """β_v [rad]."""
        return math.radians(self.turning_deg)

    @property
    def exit_point(self) -> np.ndarray:
        """End of the arc [m]."""
        return self.radius * np.array([math.sin(self.turning), 1.0 - math.cos(self.turning)])

    @property
    def exit_direction(self) -> np.ndarray:
        """Unit tangent of the wall past the arc, the direction of the inviscid outflow [-]."""
        return np.array([math.cos(self.turning), math.sin(self.turning)])

    @property
    def arc_length(self) -> float:
        """R β_v [m]."""
        return self.radius * self.turning

    @property
    def wetted_length(self) -> float:
        """Length of the wetted curve from the lead-in's start to the lead-out's end [m]."""
        return self.lead_in + self.arc_length + self.lead_out

    def curve(self, step: float) -> np.ndarray:
        """The wetted curve as a polyline [m], points at most ``step`` apart along it.

        Examples
        --------
        >>> c = CurvedVane(0.05, 165.0, 0.02, 0.01).curve(0.001)
        >>> c[0].tolist(), bool(np.all(np.linalg.norm(np.diff(c, axis=0), axis=1) <= 0.001 + 1e-12))
        ([-0.02, 0.0], True)
        """
        if not step > 0.0:
            raise DimensionError(f"curve step must be > 0 m (got {step})")
        n_arc = max(2, math.ceil(self.arc_length / step))
        theta = np.linspace(0.0, self.turning, n_arc + 1)
        arc = self.radius * np.stack([np.sin(theta), 1.0 - np.cos(theta)], axis=1)
        parts = [arc]
        if self.lead_in > 0.0:
            n = max(1, math.ceil(self.lead_in / step))
            parts.insert(0, np.stack([np.linspace(-self.lead_in, 0.0, n + 1)[:-1], np.zeros(n)], axis=1))
        if self.lead_out > 0.0:
            n = max(1, math.ceil(self.lead_out / step))
            s = np.linspace(0.0, self.lead_out, n + 1)[1:]
            parts.append(self.exit_point + s[:, None] * self.exit_direction)
        return np.vstack(parts)

    def surface(self, step: float) -> trimesh.Trimesh:
        """3D: the wetted curve extruded over the width, face normals into the fluid.

        Examples
        --------
        The area is the wetted length times the width:

        >>> v = CurvedVane(0.05, 90.0, 0.02, 0.01, width=0.04)
        >>> round(float(v.surface(0.002).area / (v.wetted_length * v.width)), 4)
        1.0
        """
        if self.width is None:
            raise DimensionError("a 2D vane (width None) has no surface; give its width")
        c = self.curve(step)
        n_z = max(1, math.ceil(self.width / step))
        z = np.linspace(-self.width / 2.0, self.width / 2.0, n_z + 1)
        vertices = np.array([[x, y, zk] for zk in z for x, y in c])
        m = len(c)
        faces = []
        for k in range(n_z):
            for i in range(m - 1):
                a, b = k * m + i, k * m + i + 1
                c_, d = a + m, b + m
                faces += [(a, c_, b), (b, c_, d)]
        mesh = trimesh.Trimesh(vertices, np.array(faces), process=False)
        # the fluid lies left of the curve: its normal is the tangent turned by +90 deg
        tangent = np.r_[c[1] - c[0], 0.0]
        left = np.array([-tangent[1], tangent[0], 0.0])
        if mesh.face_normals[0] @ left < 0.0:
            mesh.invert()
        return mesh


__all__ = ["CurvedVane"]
