"""Geometry files (josephine.geometry.outlines) and the regions and bodies of system/particleDict
read from them (`type mesh`).

The shapes are known exactly: a trapezoidal submerged breakwater (base 0.6 m, crest 0.2 m,
height 0.15 m) and a unit square with a 0.2 m square hole, written here by meshio in each
format as meshes whose sides are cut into several edges, or as lines; and
tests/data/geometry/breakwater.msh, the same trapezoid meshed by gmsh itself (its .geo beside
it). Their outlines must come back as the shapes' vertices, and a region or body read from a
file must give the very particles (positions, masses, densities) and markers that the same
outline typed as a polygon gives: compared for equality, since both go through one code path
(josephine.particles.generate, josephine.boundaries.immersed) from the same vertices. Every
mistake in a geometry file must be an error naming the particleDict line of `file`, the
keyword and the geometry file.
"""

from __future__ import annotations

import re
from pathlib import Path

import meshio
import numpy as np
import pytest
from casebuilder import run_program, write_case

from josephine.boundaries.immersed import make_body, marker_points
from josephine.case.settings import PhysicalSettings, read_particles
from josephine.errors import JosephineError
from josephine.geometry.outlines import read_curves, read_outlines
from josephine.geometry.polygons import signed_area
from josephine.particles.generate import generate_particles
from josephine.particles.memory import count_particles

PD = "system/particleDict"
GEOMETRY = "constant/geometry"
GMSH_BREAKWATER = Path(__file__).resolve().parents[1] / "data" / "geometry" / "breakwater.msh"
PHYSICAL = PhysicalSettings(rho0=1000.0, mu=0.0, c0=20.0, gravity=(0.0, -9.81))
DX = 0.01

# counter-clockwise from the lowest-left vertex, as read_outlines gives them
TRAPEZOID = np.array([(0.0, 0.0), (0.6, 0.0), (0.4, 0.15), (0.2, 0.15)])
SQUARE = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
HOLE = np.array([(0.4, 0.4), (0.4, 0.6), (0.6, 0.6), (0.6, 0.4)])  # clockwise: a hole


# --------------------------------------------------------------------------------------------
# geometry files
# --------------------------------------------------------------------------------------------
def trapezoid_mesh(cell: str, along: int = 6, up: int = 3) -> meshio.Mesh:
    """The trapezoid as a structured mesh of quads (or each quad cut into two triangles), its
    base and crest cut into `along` edges and its slopes into `up`: its outline has the four
    corners and 2 (along + up) - 4 vertices on its sides."""
    s = np.linspace(0.0, 1.0, along + 1)[None, :, None]
    t = np.linspace(0.0, 1.0, up + 1)[:, None, None]
    bottom = (1 - s) * TRAPEZOID[0] + s * TRAPEZOID[1]
    top = (1 - s) * TRAPEZOID[3] + s * TRAPEZOID[2]
    xy = ((1 - t) * bottom + t * top).reshape(-1, 2)
    return meshio.Mesh(np.column_stack([xy, np.zeros(len(xy))]), _grid_cells(along, up, cell))


def _grid_cells(nx: int, ny: int, cell: str, keep=lambda i, j: True) -> list:
    """The cells of an nx x ny grid of nodes numbered row by row (those `keep` keeps)."""
    quads = np.array(
        [
            (k, k + 1, k + nx + 2, k + nx + 1)
            for j in range(ny)
            for i in range(nx)
            if keep(i, j)
            for k in [j * (nx + 1) + i]
        ]
    )
    if cell == "quad":
        return [("quad", quads)]
    return [("triangle", np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]))]


def holed_square_mesh(cell: str) -> meshio.Mesh:
    """The unit square on a 10 x 10 grid without the 2 x 2 cells of the hole."""
    g = np.linspace(0.0, 1.0, 11)
    xx, yy = np.meshgrid(g, g)
    points = np.column_stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)])
    return meshio.Mesh(
        points, _grid_cells(10, 10, cell, lambda i, j: not (4 <= i < 6 and 4 <= j < 6))
    )


def lines_mesh(*polylines, closed=True) -> meshio.Mesh:
    """Line cells along the polylines (closed: back to their first vertex)."""
    points, cells = [], []
    for polyline in polylines:
        start = len(points)
        points.extend(polyline)
        n = len(polyline)
        ends = [(start + k, start + (k + 1) % n) for k in range(n if closed else n - 1)]
        cells.extend(ends)
    xy = np.asarray(points, dtype=float)
    return meshio.Mesh(np.column_stack([xy, np.zeros(len(xy))]), [("line", np.array(cells))])


def write(mesh: meshio.Mesh, path: Path, file_format: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    options = {"binary": False} if file_format == "gmsh22" else {}
    meshio.write(path, mesh, file_format=file_format, **options)
    return path


MESH_FORMATS = [
    ("a.msh", "gmsh22", "triangle"),  # gmsh 2.2, ASCII
    ("a.msh", "gmsh", "quad"),  # gmsh 4.1, binary
    ("a.vtu", "vtu", "quad"),
    ("a.vtk", "vtk", "triangle"),
    ("a.obj", "obj", "quad"),
]


@pytest.mark.parametrize(
    "name, file_format, cell", MESH_FORMATS, ids=["msh22", "msh41", "vtu", "vtk", "obj"]
)
def test_outline_of_a_mesh(tmp_path, name, file_format, cell):
    path = write(trapezoid_mesh(cell), tmp_path / name, file_format)
    outlines = read_outlines(path)
    assert len(outlines) == 1
    np.testing.assert_array_equal(outlines[0], TRAPEZOID)  # the corners, written exactly


def test_outline_of_cells_that_do_not_share_their_nodes(tmp_path):
    # each triangle with its own copy of its three nodes, as some exporters write
    mesh = trapezoid_mesh("triangle")
    triangles = mesh.cells[0].data
    apart = meshio.Mesh(
        mesh.points[triangles.reshape(-1)], [("triangle", np.arange(triangles.size).reshape(-1, 3))]
    )
    (outline,) = read_outlines(write(apart, tmp_path / "apart.vtu", "vtu"))
    np.testing.assert_array_equal(outline, TRAPEZOID)


def test_outline_of_the_gmsh_file():
    (outline,) = read_outlines(GMSH_BREAKWATER)
    np.testing.assert_array_equal(outline, TRAPEZOID)
    # gmsh cut the sides into several edges and wrote the physical curves as line cells too:
    # the outline is the triangles' boundary, without the vertices along the sides
    mesh = meshio.gmsh.read(GMSH_BREAKWATER)
    assert {block.type for block in mesh.cells} >= {"line", "triangle"}
    assert sum(len(b.data) for b in mesh.cells if b.type == "line") > 4


@pytest.mark.parametrize(
    "name, file_format", [("a.msh", "gmsh22"), ("a.vtu", "vtu"), ("a.vtk", "vtk")]
)
def test_outline_of_lines_with_a_hole(tmp_path, name, file_format):
    # the outer square's sides cut in two; the hole written counter-clockwise
    outer = [(0, 0), (0.5, 0), (1, 0), (1, 1), (0, 1), (0, 0.5)]
    path = write(lines_mesh(outer, HOLE[::-1]), tmp_path / name, file_format)
    outlines = read_outlines(path)
    assert len(outlines) == 2
    np.testing.assert_array_equal(outlines[0], SQUARE)
    np.testing.assert_array_equal(outlines[1], HOLE)


@pytest.mark.parametrize("cell", ["quad", "triangle"])
def test_outline_of_a_mesh_with_a_hole(tmp_path, cell):
    path = write(holed_square_mesh(cell), tmp_path / "holed.vtu", "vtu")
    outer, hole = read_outlines(path)
    np.testing.assert_array_equal(outer, SQUARE)
    np.testing.assert_allclose(hole, HOLE, rtol=0, atol=1e-15)  # linspace's 0.4, 0.6
    assert signed_area(outer) > 0 > signed_area(hole)


def test_scale_and_translate(tmp_path):
    millimetres = trapezoid_mesh("quad")
    millimetres.points *= 1000.0
    path = write(millimetres, tmp_path / "mm.vtu", "vtu")
    (outline,) = read_outlines(path, scale=0.001, translate=(2.0, -0.5))
    # one product and one sum per coordinate: equal but for their rounding
    np.testing.assert_allclose(outline, TRAPEZOID + (2.0, -0.5), rtol=0, atol=1e-12)


def test_open_polyline_is_a_curve_not_an_outline(tmp_path):
    # a bed profile from its deep end: flat, a 1:20 slope in two edges, flat again
    bed = [(3.0, 0.2), (2.0, 0.2), (1.5, 0.175), (1.0, 0.15), (0.0, 0.15)][::-1]
    path = write(lines_mesh(bed[::-1], closed=False), tmp_path / "bed.vtu", "vtu")
    (curve,) = read_curves(path)
    assert not curve.closed
    np.testing.assert_array_equal(curve.points, [(0.0, 0.15), (1.0, 0.15), (2.0, 0.2), (3.0, 0.2)])
    with pytest.raises(JosephineError, match="is open, where a closed outline is needed"):
        read_outlines(path)


# --------------------------------------------------------------------------------------------
# regions and bodies of particleDict
# --------------------------------------------------------------------------------------------
def case_with(root: Path, fluid: dict, bodies: dict | None = None) -> Path:
    particles = {"dx": DX, "fluid": fluid}
    if bodies:
        particles["bodies"] = bodies
    return write_case(root, control={}, particles=particles)


def polygon_of(points) -> dict:
    return {"type": "polygon", "points": [[x, y, 0.0] for x, y in points]}


def particles_of(case: Path):
    return generate_particles(read_particles(case).regions, DX, PHYSICAL)


@pytest.mark.parametrize("source", ["gmsh", "meshio"])
def test_mesh_region_gives_the_polygons_particles(tmp_path, source):
    mesh_case = case_with(tmp_path / "mesh", {"water": {"type": "mesh", "file": "breakwater.msh"}})
    target = mesh_case / GEOMETRY / "breakwater.msh"
    if source == "gmsh":
        target.parent.mkdir(parents=True)
        target.write_bytes(GMSH_BREAKWATER.read_bytes())
    else:
        write(trapezoid_mesh("triangle"), target, "gmsh")
    typed = particles_of(case_with(tmp_path / "typed", {"water": polygon_of(TRAPEZOID)}))
    read = particles_of(mesh_case)
    assert len(read) > 500  # 0.06 m^2 over dx^2: the whole trapezoid
    np.testing.assert_array_equal(read.y, typed.y)  # positions, velocities, densities
    np.testing.assert_array_equal(read.m, typed.m)


def test_mesh_region_scaled_and_translated(tmp_path):
    region = {"type": "mesh", "file": "mm.vtu", "scale": 0.001, "translate": [2.0, 0.0, 0.0]}
    mesh_case = case_with(tmp_path / "mesh", {"water": region})
    millimetres = trapezoid_mesh("quad")
    millimetres.points *= 1000.0
    write(millimetres, mesh_case / GEOMETRY / "mm.vtu", "vtu")
    typed = particles_of(case_with(tmp_path / "typed", {"water": polygon_of(TRAPEZOID + (2, 0))}))
    read = particles_of(mesh_case)
    assert len(read) == len(typed)
    # the vertices, hence the lattice's corner, equal but for the rounding of the transform
    np.testing.assert_allclose(read.y, typed.y, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(read.m, typed.m, rtol=1e-12)


def test_mesh_region_leaves_its_hole_empty(tmp_path):
    dx = 0.05
    case = write_case(
        tmp_path,
        control={},
        particles={"dx": dx, "fluid": {"water": {"type": "mesh", "file": "holed.msh"}}},
    )
    write(holed_square_mesh("triangle"), case / GEOMETRY / "holed.msh", "gmsh22")
    settings = read_particles(case)
    (region,) = settings.regions
    assert region.shape == "polygon" and region.source == f"{GEOMETRY}/holed.msh"
    assert len(region.holes) == 1
    xy = generate_particles(settings.regions, dx, PHYSICAL).y[:, :2]
    # the unit square's 20 x 20 cells but the 4 x 4 whose centres are in the hole
    centres = (np.stack(np.meshgrid(np.arange(20), np.arange(20)), -1).reshape(-1, 2) + 0.5) * dx
    in_hole = ((centres > 0.4) & (centres < 0.6)).all(axis=1)
    assert in_hole.sum() == 16
    expected = {tuple(c) for c in np.round(centres[~in_hole] / dx - 0.5).astype(int)}
    assert {tuple(c) for c in np.round(xy / dx - 0.5).astype(int)} == expected
    assert len(xy) == 384 == count_particles(settings.regions, dx)


@pytest.mark.parametrize("source", ["gmsh", "meshio"])
def test_mesh_body_gives_the_polygons_markers(tmp_path, source):
    water = {"type": "box", "min": [-0.2, 0, 0], "max": [0.8, 0.4, 0]}
    bodies = {
        "read": {"type": "mesh", "file": "breakwater.msh", "markerSpacing": 0.016},
        "typed": {**polygon_of(TRAPEZOID), "markerSpacing": 0.016},
    }
    case = case_with(tmp_path, {"water": water}, bodies)
    target = case / GEOMETRY / "breakwater.msh"
    if source == "gmsh":
        target.parent.mkdir(parents=True)
        target.write_bytes(GMSH_BREAKWATER.read_bytes())
    else:
        write(trapezoid_mesh("quad"), target, "gmsh")
    read, typed = read_particles(case).bodies
    assert read.shape == "polygon"
    markers = marker_points(read)
    assert len(markers) == 38 + 16 + 13 + 16  # ceil(side / 0.016) along each side
    np.testing.assert_array_equal(markers, marker_points(typed))
    assert make_body(read, DX).closed


def test_josephine_particles_fills_a_mesh_region(tmp_path):
    case = case_with(tmp_path, {"water": {"type": "mesh", "file": "breakwater.msh"}})
    (case / GEOMETRY).mkdir(parents=True)
    (case / GEOMETRY / "breakwater.msh").write_bytes(GMSH_BREAKWATER.read_bytes())
    out = run_program("josephineParticles", case, env={"NUMBA_NUM_THREADS": "1"}).stdout
    assert f"Region water: the outline of {GEOMETRY}/breakwater.msh, 4 vertices" in out
    n = len(particles_of(case))
    assert f"Wrote {n} particles" in out


# --------------------------------------------------------------------------------------------
# errors: each names the particleDict line of `file`, the keyword and the geometry file
# --------------------------------------------------------------------------------------------
def bow_tie(path: Path) -> None:
    write(lines_mesh([(0, 0), (1, 1), (1, 0), (0, 1)]), path, "vtu")


def touching_triangles(path: Path) -> None:
    points = np.array([(0, 0, 0), (1, 0, 0), (0.5, 0.5, 0), (1, 1, 0), (0, 1, 0)], float)
    write(meshio.Mesh(points, [("triangle", np.array([[0, 1, 2], [2, 3, 4]]))]), path, "gmsh")


def hole_touching_the_outline(path: Path) -> None:
    write(lines_mesh(SQUARE, [(0.5, 0.0), (0.6, 0.2), (0.4, 0.2)]), path, "vtu")


def folded(path: Path) -> None:
    write(lines_mesh([(0, 0), (2, 0), (2, 1), (2, 0.5)]), path, "vtu")


def not_planar(path: Path) -> None:
    mesh = trapezoid_mesh("quad")
    mesh.points[:, 2] = 0.1 * mesh.points[:, 0]
    write(mesh, path, "vtu")


def tetrahedron(path: Path) -> None:
    points = np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], float)
    write(meshio.Mesh(points, [("tetra", np.array([[0, 1, 2, 3]]))]), path, "vtu")


def obj_lines(path: Path) -> None:
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3 1\n")


def garbage(path: Path) -> None:
    path.write_text("this is not a mesh\n")


def open_curve(path: Path) -> None:
    write(lines_mesh([(0, 0), (1, 0), (1, 1)], closed=False), path, "gmsh22")


def two_pieces(path: Path) -> None:
    write(lines_mesh(SQUARE, SQUARE + 2.0), path, "vtu")


def holed(path: Path) -> None:
    write(holed_square_mesh("quad"), path, "vtu")


@pytest.mark.parametrize(
    "name, make, expected",
    [
        ("absent.msh", None, "cannot find this geometry file"),
        ("shape.stl", garbage, "unsupported geometry format '.stl'"),
        ("garbage.msh", garbage, "cannot read it as a gmsh file"),
        ("garbage.vtu", garbage, "cannot read it as a vtu file"),
        ("open.msh", open_curve, "curve from (0, 0) to (1, 1) is open"),
        ("bowtie.vtu", bow_tie, "self-intersecting: the edges"),
        (
            "touching.msh",
            touching_triangles,
            "self-intersecting: 4 of its edges meet at (0.5, 0.5)",
        ),
        ("touching.vtu", hole_touching_the_outline, "self-intersecting: the edges"),
        ("folded.vtu", folded, "self-intersecting: it turns back along itself at (2, 1)"),
        ("tilted.vtu", not_planar, "not planar: z goes from 0 to 0.06"),
        ("solid.vtu", tetrahedron, "3D cells (tetra)"),
        ("lines.obj", obj_lines, "neither 2D cells nor lines (meshio reads an .obj"),
        ("pieces.vtu", two_pieces, "2 separate pieces, where region 'water' is one"),
    ],
    ids=lambda v: v.split(".")[0] if isinstance(v, str) and "." in v and " " not in v else "",
)
def test_bad_geometry_file_of_a_region(tmp_path, name, make, expected):
    case = case_with(tmp_path, {"water": {"type": "mesh", "file": name}})
    if make is not None:
        (case / GEOMETRY).mkdir(parents=True)
        make(case / GEOMETRY / name)
    check_error(case, "file", expected, f"{GEOMETRY}/{name}", "fluid/water")


def test_body_from_a_file_with_a_hole(tmp_path):
    water = {"type": "box", "min": [-0.2, 0, 0], "max": [1.2, 1.2, 0]}
    case = case_with(tmp_path, {"water": water}, {"block": {"type": "mesh", "file": "h.vtu"}})
    (case / GEOMETRY).mkdir(parents=True)
    holed(case / GEOMETRY / "h.vtu")
    expected = "2 closed loops (holes or separate pieces), where body 'block' needs one"
    check_error(case, "file", expected, f"{GEOMETRY}/h.vtu", "bodies/block")


def test_non_positive_scale(tmp_path):
    case = case_with(tmp_path, {"water": {"type": "mesh", "file": "a.vtu", "scale": 0}})
    check_error(case, "scale", "must be positive", "fluid/water")


def test_josephine_particles_reports_a_bad_file_without_traceback(tmp_path):
    case = case_with(tmp_path, {"water": {"type": "mesh", "file": "absent.msh"}})
    with pytest.raises(AssertionError) as info:
        run_program("josephineParticles", case, env={"NUMBA_NUM_THREADS": "1"})
    message = " ".join(str(info.value).split())  # the program wraps its message
    assert "failed (1)" in message and "Traceback" not in message
    assert "josephineParticles: error:" in message
    line = line_of(case, "file")
    assert f"{PD}:{line}: keyword 'file': {GEOMETRY}/absent.msh: cannot find this" in message


def check_error(case: Path, keyword: str, *expected: str) -> None:
    """read_particles fails with a message at the particleDict line of `keyword` that holds
    every `expected` piece."""
    with pytest.raises(JosephineError) as info:
        read_particles(case)
    text = str(info.value)
    line = line_of(case, keyword)
    assert info.value.line == line and f"{PD}:{line}: keyword '{keyword}'" in text, text
    assert "Traceback" not in text
    for piece in expected:
        assert piece in text, f"{piece!r} not in {text!r}"


def line_of(case: Path, keyword: str) -> int:
    """The line of particleDict where `keyword` is written (once)."""
    lines = (case / PD).read_text().splitlines()
    (line,) = [i + 1 for i, s in enumerate(lines) if re.match(rf"\s*{keyword}\s", s)]
    return line


# --------------------------------------------------------------------------------------------
# polyline walls from a line file
# --------------------------------------------------------------------------------------------
BED = [(-0.1, 0.0), (1.0, 0.0), (3.0, 0.1), (4.0, 0.1)]  # flat, a 1:20 slope, flat


def beach_case(root: Path, bed: dict) -> Path:
    water = {"type": "box", "min": [0, 0.0, 0], "max": [0.9, 0.08, 0]}
    walls = {"left": {"point": [0, 0, 0], "normal": [1, 0, 0]}, "bed": bed}
    return write_case(root, control={}, particles={"dx": DX, "walls": walls, "fluid": {"w": water}})


@pytest.mark.parametrize("file_format, name", [("vtu", "bed.vtu"), ("gmsh22", "bed.msh")])
def test_polyline_wall_from_a_line_file_is_the_typed_one(tmp_path, file_format, name):
    typed = beach_case(tmp_path / "typed", {"type": "polyline", "points": [[*p, 0] for p in BED]})
    read = beach_case(
        tmp_path / "read",
        {"type": "polyline", "file": name, "scale": 0.001, "translate": [-0.1, 0, 0]},
    )
    # the bed drawn in millimetres from x = -0.1 m, with a vertex where it does not turn
    millimetres = [(1000 * (x + 0.1), 1000 * y) for x, y in BED]
    millimetres.insert(2, (1000 * 2.1, 50.0))
    write(lines_mesh(millimetres, closed=False), read / GEOMETRY / name, file_format)
    (typed_bed,) = [w for w in read_particles(typed).walls if w.name == "bed"]
    (read_bed,) = [w for w in read_particles(read).walls if w.name == "bed"]
    np.testing.assert_allclose(read_bed.points, typed_bed.points, rtol=0, atol=1e-12)
    assert read_bed.fluid_side == typed_bed.fluid_side


def test_polyline_wall_takes_one_open_curve_and_not_both_points_and_a_file(tmp_path):
    case = beach_case(tmp_path / "closed", {"type": "polyline", "file": "square.vtu"})
    write(lines_mesh(SQUARE), case / GEOMETRY / "square.vtu", "vtu")
    expected = "polyline wall 'bed' takes one open curve (a bed from end to end), the file holds"
    check_error(case, "file", expected, f"{GEOMETRY}/square.vtu", "walls/bed")
    both = {"type": "polyline", "file": "bed.vtu", "points": [[*p, 0] for p in BED]}
    case = beach_case(tmp_path / "both", both)
    write(lines_mesh(BED, closed=False), case / GEOMETRY / "bed.vtu", "vtu")
    check_error(case, "points", "give its points or a file, not both", "walls/bed")
