"""Off-screen pictures of the particles of one time, coloured by a field (pyvista).

VTK draws with OpenGL. Without a display (a server, CI) it needs EGL or OSMesa, which VTK's
wheels load at run time: EGL from libEGL.so.1 with a vendor library (Mesa's libegl-mesa0 and
the software rasteriser of libgl1-mesa-dri, or a GPU driver), OSMesa from libOSMesa.so.8.
Where neither works VTK crashes instead of reporting it, so `offscreen_problem` first renders
a few pixels in a child process and names what is missing.
"""

from __future__ import annotations

import ctypes
import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from josephine.errors import JosephineError
from josephine.io.atomic import atomic_write_bytes

# field -> (legend title, values from (particles, pressure))
RENDER_FIELDS = {
    "U": ("U magnitude (m/s)", lambda p, pressure: np.hypot(p.y[:, 2], p.y[:, 3])),
    "Ux": ("Ux (m/s)", lambda p, pressure: p.y[:, 2]),
    "Uy": ("Uy (m/s)", lambda p, pressure: p.y[:, 3]),
    "p": ("p (Pa)", lambda p, pressure: pressure),
    "rho": ("rho (kg/m^3)", lambda p, pressure: p.y[:, 4]),
    "m": ("m (kg/m)", lambda p, pressure: p.m),
    "kind": ("kind", lambda p, pressure: p.kind.astype(float)),
    "id": ("id", lambda p, pressure: p.id.astype(float)),
}

_WINDOW = "VTK_DEFAULT_OPENGL_WINDOW"
_EGL, _OSMESA = "vtkEGLRenderWindow", "vtkOSOpenGLRenderWindow"
INSTALL_HINT = (
    "On Debian or Ubuntu, 'apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri' gives EGL "
    "with Mesa's software rendering (or 'apt-get install libosmesa6' gives OSMesa); or run "
    "where a display is set (DISPLAY)."
)

_PROBE = """
import numpy as np
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL render window)
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow, vtkWindowToImageFilter
window = vtkRenderWindow()
window.SetOffScreenRendering(1)
window.SetSize(8, 8)
renderer = vtkRenderer()
renderer.SetBackground(1.0, 0.0, 0.0)
window.AddRenderer(renderer)
window.Render()
grab = vtkWindowToImageFilter()
grab.SetInput(window)
grab.Update()
pixels = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
assert (pixels[:, 0] > 200).all() and (pixels[:, 1] < 50).all(), "the pixels are not red"
print(window.GetClassName())
"""


def _loads(library: str) -> bool:
    try:
        ctypes.CDLL(library)
    except OSError:
        return False
    return True


def _probe(window_class: str | None) -> tuple[bool, str]:
    """Render a few red pixels in a child process with `window_class` (None: VTK's choice);
    (worked, what went wrong)."""
    env = dict(os.environ)
    if window_class is not None:
        env[_WINDOW] = window_class
    try:
        result = subprocess.run(
            [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=120
        )
    except subprocess.TimeoutExpired:
        return False, "a test render did not finish in 120 s"
    if result.returncode == 0:
        return True, ""
    if result.returncode < 0:
        return False, f"a test render crashed (signal {-result.returncode})"
    lines = [line for line in result.stderr.strip().splitlines() if line.strip()]
    return False, "a test render failed" + (f" ({lines[-1].strip()})" if lines else "")


def offscreen_problem() -> str | None:
    """None where pyvista can render off screen here (choosing EGL or OSMesa for VTK when
    there is no display and no VTK_DEFAULT_OPENGL_WINDOW); otherwise why not, in one
    paragraph naming the missing library."""
    if os.environ.get(_WINDOW):
        library = {_EGL: "libEGL.so.1", _OSMESA: "libOSMesa.so.8"}.get(os.environ[_WINDOW])
        if library is not None and not _loads(library):
            ok, why = False, f"{library} is not installed"
        else:
            ok, why = _probe(None)
        if ok:
            return None
        return (
            f"cannot render off screen with {_WINDOW}={os.environ[_WINDOW]}: {why}. "
            f"Unset {_WINDOW} to let josephinePlot choose, or install what it needs. "
            + INSTALL_HINT
        )
    if os.environ.get("DISPLAY") and _loads("libGL.so.1"):
        ok, why = _probe(None)
        if ok:
            return None
    tried = []
    for window_class, library in ((_EGL, "libEGL.so.1"), (_OSMESA, "libOSMesa.so.8")):
        if not _loads(library):
            tried.append(f"{library} is not installed")
            continue
        ok, why = _probe(window_class)
        if ok:
            os.environ[_WINDOW] = window_class
            return None
        tried.append(f"{library} is there but {why}")
    return (
        "cannot render off screen: VTK needs OpenGL, which without a display comes from EGL "
        f"or OSMesa, and here {' and '.join(tried)}. " + INSTALL_HINT
    )


def colour_range(values: np.ndarray) -> tuple[float, float]:
    """The colour bar's range: the 0.5 to 99.5 percentiles, so that a few splashing
    particles do not wash out the rest (those beyond get the end colours)."""
    low, high = np.percentile(values, [0.5, 99.5]) if len(values) else (0.0, 1.0)
    if not high > low:
        low, high = float(np.min(values)), float(np.max(values))
    if not high > low:
        low, high = low - 0.5, high + 0.5
    return float(low), float(high)


def render_particles(
    path: Path,
    xy: np.ndarray,
    values: np.ndarray,
    *,
    title: str,
    caption: str,
    dx: float,
    width: int = 1600,
) -> Path:
    """The particles at `xy` (N, 2) as discs of about the spacing `dx`, coloured by `values`,
    seen from +z with a colour bar titled `title` and the text `caption`, as a PNG written
    atomically. Call `offscreen_problem` first."""
    import matplotlib.image
    import pyvista

    lo, hi = xy.min(axis=0) - dx, xy.max(axis=0) + dx
    span = hi - lo
    bar, top = 150, 60  # pixels below the particles (colour bar) and above (caption)
    height = int(np.clip(width * span[1] / span[0] + bar + top, 300, 1600))
    view = height - bar - top
    ppm = min(view / span[1], width / span[0])  # pixels per metre
    total = height / (2.0 * ppm)  # half the window's height (m)
    bottom_px = bar + (view - span[1] * ppm) / 2.0  # where lo[1] is drawn
    centre_y = lo[1] + total - bottom_px / ppm
    plotter = pyvista.Plotter(off_screen=True, window_size=(width, height))
    try:
        plotter.set_background("white")
        cloud = pyvista.PolyData(np.column_stack([xy, np.zeros(len(xy))]))
        cloud.point_data[title] = values
        plotter.add_points(
            cloud,
            scalars=title,
            cmap="viridis",
            clim=colour_range(values),
            point_size=max(2.0, 1.15 * dx * ppm),
            render_points_as_spheres=True,
            scalar_bar_args={
                "title": title,
                "color": "black",
                "vertical": False,
                "position_x": 0.25,
                "position_y": 0.03,
                "width": 0.5,
                "height": 0.6 * bar / height,
                "fmt": "%.4g",
                "n_labels": 4,
                "title_font_size": 16,
                "label_font_size": 13,
            },
        )
        plotter.add_text(caption, position="upper_left", font_size=11, color="black")
        camera = plotter.camera
        centre = (lo[0] + span[0] / 2.0, centre_y, 0.0)
        camera.focal_point = centre
        camera.position = (centre[0], centre[1], 10.0 * max(span))
        camera.up = (0.0, 1.0, 0.0)
        camera.parallel_projection = True
        camera.parallel_scale = total
        plotter.renderer.ResetCameraClippingRange()
        image = plotter.screenshot(return_img=True)
    finally:
        plotter.close()
    if image is None or np.ptp(image) == 0:
        raise JosephineError(
            "the off-screen render came out blank (OpenGL drew nothing). " + INSTALL_HINT
        )
    buffer = io.BytesIO()
    matplotlib.image.imsave(buffer, image, format="png")
    atomic_write_bytes(path, buffer.getvalue())
    return path
