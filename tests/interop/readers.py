"""Reading as VTK, meshio and Gmsh read: for files those tools write or read (the shared real
meshes, Gmsh binary output, VTK legacy files with float points, string arrays and 5.1 layout,
Abaqus decks), hexconvert must give the same hexes, and hexquality --verdict the same minimum
scaled Jacobian and the same inverted count as vtkMeshQuality on what the other tool read.
usage: readers.py DATA TMP   (prints ok / not ok lines and "N passed, N failed")."""
import os, subprocess, sys, io, contextlib, warnings
import numpy as np
import vtk, meshio
from vtk.util.numpy_support import vtk_to_numpy, numpy_to_vtk
warnings.filterwarnings("ignore")
data, tmp = sys.argv[1], sys.argv[2]
passed = failed = 0


def report(ok, what, detail=""):
    global passed, failed
    passed += bool(ok)
    failed += not ok
    print(("ok - " if ok else "not ok - ") + what + ("" if ok or not detail else ": " + detail))


def ours(path, *flags):
    """Per-hex Verdict scaled Jacobian of hexconvert's reading (orientation kept as in the
    file, so that it is comparable with what VTK computes on the file's own numbering)."""
    conv = subprocess.run(["hexconvert", "-q", "--keep-orientation", *flags, path], capture_output=True)
    if conv.returncode:
        return None, conv.stderr.decode().strip()
    out = subprocess.run(["hexquality", "--verdict", "--per-hex"], input=conv.stdout, capture_output=True)
    rows = [l.split("\t") for l in out.stdout.decode().strip().split("\n")]
    col = rows[0].index("scaled_jacobian")
    return np.array([float(r[col]) for r in rows[1:]]), ""


def vtk_quality(grid):
    q = vtk.vtkMeshQuality()
    q.SetInputData(grid)
    q.SetHexQualityMeasureToScaledJacobian()
    q.Update()
    a = vtk_to_numpy(q.GetOutput().GetCellData().GetArray("Quality"))
    t = vtk_to_numpy(grid.GetCellTypesArray()) if grid.GetNumberOfCells() else np.array([])
    return a[t == 12]


def grid_of(points, hexes):
    g = vtk.vtkUnstructuredGrid()
    p = vtk.vtkPoints()
    p.SetData(numpy_to_vtk(np.ascontiguousarray(points, dtype=points.dtype), deep=True))
    g.SetPoints(p)
    for h in hexes:
        ids = vtk.vtkIdList()
        for v in h:
            ids.InsertNextId(int(v))
        g.InsertNextCell(12, ids)
    return g


def compare(name, theirs, path, *flags):
    mine, err = ours(path, *flags)
    if mine is None:
        report(False, "%s: hexconvert reads it" % name, err)
        return
    same = len(mine) == len(theirs) and np.array_equal(mine, theirs)
    report(len(mine) == len(theirs), "%s: %d hexes as the other tool reads" % (name, len(theirs)),
           "ours %d" % len(mine))
    if len(mine) != len(theirs):
        return
    report(mine.min() == theirs.min(), "%s: minimum scaled Jacobian %.17g equal" % (name, theirs.min()),
           "ours %.17g" % mine.min())
    report(int((mine < 0).sum()) == int((theirs < 0).sum()),
           "%s: inverted count %d equal" % (name, int((theirs < 0).sum())), "ours %d" % int((mine < 0).sum()))
    report(same, "%s: every hex's scaled Jacobian equal" % name,
           "max difference %g" % np.max(np.abs(mine - theirs)))


def vtk_file(path):
    r = vtk.vtkUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


# VTK legacy files as VTK reads them (upper-case FLOAT, float32 points, an inverted hex).
for rel in ("unstructured/hexdom_mountwithhole_hex.vtk", "unstructured/hexdom_hepta_hex.vtk",
            "unstructured/hexdom_bunny_hex_improve.vtk", "real/gmds_hexa.vtk", "real/sfepy_acoustic_wg.vtk",
            "vtk-written/pyvista_hexa.vtk"):
    path = os.path.join(data, rel)
    if os.path.exists(path):
        compare(os.path.basename(rel) + " (VTK)", vtk_quality(vtk_file(path)), path)

# A mesh written by VTK itself in 4.2 and 5.1, ASCII and binary, float points, with a string
# array, colour scalars and information keys; and UNISIM's degenerate cells when there.
src = os.path.join(data, "unstructured/hexdom_mountwithhole_hex.vtk")
if os.path.exists(src):
    g = vtk_file(src)
    s = vtk.vtkStringArray()
    s.SetName("label")
    for i in range(g.GetNumberOfCells()):
        s.InsertNextValue("cell %d" % i)
    g.GetCellData().AddArray(s)
    c = vtk.vtkUnsignedCharArray()
    c.SetName("rgb")
    c.SetNumberOfComponents(3)
    for i in range(g.GetNumberOfPoints()):
        c.InsertNextTuple3(i % 256, 0, 255)
    g.GetPointData().SetScalars(c)
    for ver in (42, 51):
        for binary in (0, 1):
            out = os.path.join(tmp, "vtkwritten_%d_%s.vtk" % (ver, "bin" if binary else "asc"))
            w = vtk.vtkUnstructuredGridWriter()
            w.SetInputData(g)
            w.SetFileVersion(ver)
            if binary:
                w.SetFileTypeToBinary()
            w.SetFileName(out)
            w.Write()
            compare(os.path.basename(out) + " (VTK-written)", vtk_quality(vtk_file(out)), out)

unisim = os.path.join(data, "vtk-written/pyvista_UNISIM-II-D.vtu")
if os.path.exists(unisim):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(unisim)
    r.Update()
    g = r.GetOutput()
    w = vtk.vtkUnstructuredGridWriter()
    w.SetInputData(g)
    w.SetFileTypeToBinary()
    out = os.path.join(tmp, "unisim.vtk")
    w.SetFileName(out)
    w.Write()
    conn = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(-1, 8)
    types = vtk_to_numpy(g.GetCellTypesArray())
    hexes = conn[types == 12] if np.all(np.diff(vtk_to_numpy(g.GetCells().GetOffsetsArray())) == 8) else None
    if hexes is not None:
        degenerate = np.array([len(set(h)) < 8 for h in hexes])
        run = subprocess.run(["hexconvert", "--drop-degenerate", "-o", os.path.join(tmp, "unisim.hexmesh"), out],
                             capture_output=True)
        msg = run.stderr.decode()
        report(run.returncode == 0 and ("dropped %d degenerate hexes" % degenerate.sum()) in msg,
               "UNISIM-II-D converts with --drop-degenerate: %d of %d hexes dropped" % (degenerate.sum(), len(hexes)),
               msg.strip()[:200])
        keep = hexes[~degenerate]
        compare("UNISIM-II-D without its degenerate cells",
                vtk_quality(grid_of(vtk_to_numpy(g.GetPoints().GetData()), keep)), out, "--drop-degenerate")

# Gmsh: binary MSH 2.2 and 4.1 as gmsh writes them, read by meshio; and our -b output read
# by gmsh (re-saved as ASCII) and by meshio.
def meshio_hexes(path):
    with contextlib.redirect_stdout(io.StringIO()):
        m = meshio.read(path)
    hexes = np.concatenate([c.data for c in m.cells if c.type == "hexahedron"])
    return m.points, hexes

gmsh_ok = subprocess.run(["sh", "-c", "command -v gmsh"], capture_output=True).returncode == 0
for geo in ("stacked_blocks", "swept_cylinder", "plate_with_holes"):
    src = os.path.join(data, "gmsh", geo + ".geo")
    if not (gmsh_ok and os.path.exists(src)):
        continue
    for fmt in ("msh22", "msh41"):
        out = os.path.join(tmp, "%s.bin.%s.msh" % (geo, fmt))
        subprocess.run(["gmsh", "-3", src, "-bin", "-format", fmt, "-o", out], capture_output=True)
        pts, hexes = meshio_hexes(out)
        compare("%s gmsh -bin %s (meshio)" % (geo, fmt), vtk_quality(grid_of(pts, hexes)), out)
        # Ours written binary, read back by gmsh and meshio.
        mine = os.path.join(tmp, "%s.ours.%s.msh" % (geo, fmt))
        subprocess.run(["hexconvert", "-q", "-b", "-t", fmt, out, "-o", mine], check=True)
        again = os.path.join(tmp, "%s.regmsh.%s.msh" % (geo, fmt))
        subprocess.run(["gmsh", mine, "-0", "-format", "msh41", "-o", again], capture_output=True)
        p1, h1 = meshio_hexes(mine)
        p2, h2 = meshio_hexes(again)
        report(len(h1) == len(hexes) and len(h2) == len(hexes),
               "%s: our binary %s read by meshio and gmsh: %d hexes" % (geo, fmt, len(hexes)),
               "meshio %d, gmsh %d" % (len(h1), len(h2)))

# Abaqus: Gmsh's C3D8 and C3D20 decks, as meshio reads the C3D8 one.
for geo in ("stacked_blocks",):
    src = os.path.join(data, "gmsh", geo + ".geo")
    if not (gmsh_ok and os.path.exists(src)):
        continue
    inp = os.path.join(tmp, geo + ".inp")
    subprocess.run(["gmsh", "-3", src, "-format", "inp", "-o", inp], capture_output=True)
    pts, hexes = meshio_hexes(inp)
    compare(geo + " Abaqus deck from gmsh (meshio)", vtk_quality(grid_of(pts, hexes)), inp)
    inp20 = os.path.join(tmp, geo + "_c3d20.inp")
    subprocess.run(["gmsh", "-3", src, "-order", "2", "-string", "Mesh.SecondOrderIncomplete=1;", "-format", "inp",
                    "-o", inp20], capture_output=True)
    compare(geo + " C3D20 deck from gmsh (its corner hexes)", vtk_quality(grid_of(pts, hexes)), inp20)

print("%d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
