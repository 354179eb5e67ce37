"""Pictures of the flow: off-screen pyvista renders of a particle snapshot, as PNG.

The fluid particles (``kind`` -1) are coloured by one point array of the snapshot (pressure [Pa]
or speed [m/s]) and the particles of the bodies (``kind`` >= 0) are drawn grey, so the walls and
buckets show as the geometry; inlet buffer particles (``kind`` <= -3, not yet in the flow) are
left out. A 2D run (every z = 0) is seen face on with a parallel projection and particles drawn
as squares of one particle spacing, so the fluid reads as a continuum; a 3D run is seen from an
oblique direction with particles as spheres.

Rendering needs no display. VTK's off-screen window on Linux is EGL (Mesa's surfaceless
platform, or the NVIDIA driver's): :func:`render_particles` asks for it through
``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`` unless the variable is set already, before the
first window is made, so no X server or Xvfb is needed; the Debian packages ``libegl1``,
``libegl-mesa0`` and ``libgl1-mesa-dri`` provide it (``.ci/run`` installs them).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import NamedTuple

import numpy as np

SCALARS = {
    "pressure": ("pressure p [Pa]", "turbo"),
    "speed": ("speed [m/s]", "viridis"),
}
"""Point arrays a picture can be coloured by: scalar-bar title and colour map."""

GEOMETRY_COLOUR = "#8f959c"
"""Colour of body (wall, bucket) particles."""

WINDOW_SIZE = (1100, 700)
"""Size of a picture [px]."""

_PLOT_WIDTH = 0.8
"""Fraction of a picture's width left of the scalar bar."""


class Picture(NamedTuple):
    """One render: a ``title``, the ``png`` bytes and the snapshot ``time`` [s]."""

    title: str
    png: bytes
    time: float


def last_snapshot(pvd: str | os.PathLike):
    """The last snapshot a ``.pvd`` collection lists.

    Parameters
    ----------
    pvd : str or path-like
        The collection file of a run (``snapshots/particles.pvd``).

    Returns
    -------
    (float, pyvista.PolyData)
        Its time [s] and its particles.

    Raises
    ------
    ValueError
        When the collection lists no snapshot, or the last one is not a readable file.
    """
    import pyvista as pv

    from reports.vtk import read_pvd

    listed = read_pvd(pvd)
    if not listed:
        raise ValueError(f"{pvd} lists no snapshot")
    time, path = listed[-1]
    if not Path(path).is_file():
        raise ValueError(f"{pvd}: the last snapshot {path} is missing")
    return time, pv.read(path)


def _spacing(points: np.ndarray) -> float:
    """Median distance to the nearest other particle [m] (the particle spacing of a lattice)."""
    from scipy.spatial import cKDTree

    if len(points) < 2:
        return 0.0
    sample = points[:: max(1, len(points) // 20000)]
    distance, _ = cKDTree(points).query(sample, k=2)
    return float(np.median(distance[:, 1]))


def render_particles(poly, scalars: str = "pressure", time: float | None = None,
                     window_size: tuple[int, int] = WINDOW_SIZE) -> bytes:
    """Render a particle snapshot off-screen: fluid coloured by ``scalars``, bodies grey.

    Parameters
    ----------
    poly : pyvista.PolyData
        Particles with the point arrays ``kind`` and ``scalars`` (as :mod:`reports.vtk` writes).
    scalars : {"pressure", "speed"}
        What colours the fluid; the colour range spans the 1st to 99th percentile, so a few
        extreme particles do not wash out the picture.
    time : float, optional
        Time of the snapshot [s], printed in a corner.
    window_size : (int, int)
        Width and height [px].

    Returns
    -------
    bytes
        The picture as PNG.

    Raises
    ------
    ValueError
        When ``scalars`` is not one of :data:`SCALARS` or the snapshot lacks it or ``kind``.
    """
    if scalars not in SCALARS:
        raise ValueError(f"scalars must be one of {', '.join(SCALARS)}, not {scalars!r}")
    for name in ("kind", scalars):
        if name not in poly.point_data:
            raise ValueError(f"the snapshot has no point array {name!r}")
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    kind = np.asarray(poly.point_data["kind"])
    points = np.asarray(poly.points, dtype=float)
    fluid, body = kind == -1, kind >= 0
    shown = points[fluid | body]
    planar = shown.size > 0 and np.ptp(shown[:, 2]) == 0.0
    title, cmap = SCALARS[scalars]
    values = np.asarray(poly.point_data[scalars], dtype=float)[fluid]
    clim = np.percentile(values, [1.0, 99.0]) if values.size else np.array([0.0, 1.0])
    if clim[1] <= clim[0]:
        clim = np.array([clim[0] - 0.5, clim[0] + 0.5])

    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    try:
        plotter.set_background("white")
        style = {"render_points_as_spheres": not planar, "point_size": 4.0}
        if body.any():
            plotter.add_points(pv.PolyData(points[body]), color=GEOMETRY_COLOUR, **style)
        if fluid.any():
            plotter.add_points(pv.PolyData(points[fluid]), scalars=values, cmap=cmap, clim=clim,
                               scalar_bar_args={"title": title, "color": "black", "vertical": True,
                                                "position_x": 0.87, "position_y": 0.1, "height": 0.7,
                                                "width": 0.06, "title_font_size": 16, "label_font_size": 14,
                                                "fmt": "%.3g"},
                               **style)
        for bar in plotter.scalar_bars.values():
            bar.SetVerticalTitleSeparation(10)  # keep the title clear of the top label
        if planar:
            _frame_plane(plotter, shown, window_size)
        else:
            plotter.view_isometric()
            plotter.add_axes(color="black")
            plotter.reset_camera()
            plotter.camera.zoom(1.0)
        _scale_points(plotter, shown, planar, window_size)
        if time is not None:
            plotter.add_text(f"t = {time:.4g} s", position=(14, window_size[1] - 34), font_size=11, color="black")
        return _png(plotter.screenshot(return_img=True))
    finally:
        plotter.close()


def _frame_plane(plotter, shown: np.ndarray, window_size) -> None:
    """Look at the xy plane face on, the particles filling the picture left of the scalar bar."""
    plotter.view_xy()
    plotter.enable_parallel_projection()
    if shown.size == 0:
        return
    low, high = shown.min(axis=0), shown.max(axis=0)
    centre, size = 0.5 * (low + high), np.maximum(high - low, 1e-12)
    aspect = window_size[0] / window_size[1]
    half_height = 0.56 * max(size[1], size[0] / (_PLOT_WIDTH * aspect)) + 2.0 * _spacing(shown)
    # Centre the particles in the part of the picture left of the scalar bar.
    shift = 2.0 * half_height * aspect * (0.5 - _PLOT_WIDTH / 2.0)
    focal = (centre[0] + shift, centre[1], 0.0)
    plotter.camera.focal_point = focal
    plotter.camera.position = (focal[0], focal[1], plotter.camera.distance)
    plotter.camera.parallel_scale = half_height


def _scale_points(plotter, shown: np.ndarray, planar: bool, window_size) -> None:
    """Make each particle about one particle spacing wide on screen."""
    spacing = _spacing(shown)
    if spacing <= 0.0:
        return
    if planar:
        metres_per_px = 2.0 * plotter.camera.parallel_scale / window_size[1]
    else:
        distance = np.linalg.norm(np.subtract(plotter.camera.position, plotter.camera.focal_point))
        metres_per_px = 2.0 * distance * np.tan(np.radians(plotter.camera.view_angle) / 2.0) / window_size[1]
    # Squares (2D) overlap a little so that a fluid that has moved off its lattice shows no seams.
    size = float(np.clip((1.5 if planar else 1.15) * spacing / metres_per_px, 1.0, 24.0))
    for actor in plotter.actors.values():
        if hasattr(actor, "prop") and hasattr(actor.prop, "point_size"):
            actor.prop.point_size = size


def _png(image: np.ndarray) -> bytes:
    """An RGB(A) image array as PNG bytes."""
    import io

    from matplotlib.image import imsave

    buf = io.BytesIO()
    imsave(buf, image, format="png")
    return buf.getvalue()


def flow_pictures(pvd: str | os.PathLike, window_size: tuple[int, int] = WINDOW_SIZE) -> list[Picture]:
    """Renders of the last snapshot of a run, coloured by pressure and by speed.

    Parameters
    ----------
    pvd : str or path-like
        The run's collection file (``snapshots/particles.pvd``).
    window_size : (int, int)
        Size of each picture [px].

    Returns
    -------
    list of Picture
        The pressure picture and the speed picture.

    Raises
    ------
    ValueError
        As :func:`last_snapshot` and :func:`render_particles` do.
    """
    time, poly = last_snapshot(pvd)
    return [Picture(f"{name} at t = {time:.4g} s", render_particles(poly, name, time, window_size), time)
            for name in SCALARS]
