"""Cross-check hexquality --verdict --per-hex against VTK's vtkMeshQuality, value by value.
usage: vtk_crosscheck.py MESH...   (MESH: a text hexmesh stream, or a VTK legacy .vtk file whose
hexahedra are checked; several in one run to start VTK once).  One line per MESH; exits 0
when every value of every MESH is identical to the bit, 1 otherwise; exits 77 when vtk is not
importable."""
import subprocess, sys
try:
    # the four modules it uses, not the whole of `import vtk` (0.4 CPU s a start, these 0.07)
    import types
    from vtkmodules.vtkCommonCore import vtkPoints, vtkIdList
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid, VTK_HEXAHEDRON
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridReader
    from vtkmodules.vtkFiltersVerdict import vtkMeshQuality
except ImportError:
    sys.exit(77)
vtk = types.SimpleNamespace(vtkPoints=vtkPoints, vtkIdList=vtkIdList,
                            vtkUnstructuredGrid=vtkUnstructuredGrid, VTK_HEXAHEDRON=VTK_HEXAHEDRON,
                            vtkUnstructuredGridReader=vtkUnstructuredGridReader,
                            vtkMeshQuality=vtkMeshQuality)

def grid_from_hexmesh(path):
    lines = open(path).read().split('\n')
    i = 1
    pts, hexes = [], []
    while not lines[i].startswith('@end'):
        kw, name, attach, count, layout = lines[i][1:].split()
        count = int(count)
        body = lines[i + 1:i + 1 + count]
        if kw == 'nodes':
            pts = [tuple(float(x) for x in l.split()) for l in body]
        elif kw == 'hexes':
            hexes = [[int(x) - 1 for x in l.split()] for l in body]
        i += 1 + count
    return pts, hexes

def grid_from_vtk(path):
    r = vtk.vtkUnstructuredGridReader(); r.SetFileName(path); r.Update()
    g = r.GetOutput()
    pts = [g.GetPoint(k) for k in range(g.GetNumberOfPoints())]
    hexes = []
    for c in range(g.GetNumberOfCells()):
        if g.GetCellType(c) == vtk.VTK_HEXAHEDRON:
            ids = g.GetCell(c).GetPointIds()
            hexes.append([ids.GetId(k) for k in range(8)])
    return pts, hexes

def check(path):
    pts, hexes = (grid_from_vtk if path.endswith('.vtk') else grid_from_hexmesh)(path)
    text = ['hexmesh 1 text', '@nodes - node %d f64x3' % len(pts)]
    text += ['%r %r %r' % tuple(p) for p in pts]
    text += ['@hexes - nodeid %d i32x8' % len(hexes)]
    text += [' '.join(str(v + 1) for v in h) for h in hexes]
    text += ['@end', '']
    out = subprocess.run(['hexquality', '--verdict', '--per-hex'], input='\n'.join(text),
                         capture_output=True, text=True, check=True).stdout.split('\n')
    cols = out[0].split('\t')
    ours = [dict(zip(cols, map(float, l.split('\t')))) for l in out[1:] if l]
    points = vtk.vtkPoints(); points.SetDataTypeToDouble()
    for p in pts:
        points.InsertNextPoint(p)
    g = vtk.vtkUnstructuredGrid(); g.SetPoints(points)
    for h in hexes:
        ids = vtk.vtkIdList()
        for v in h:
            ids.InsertNextId(v)
        g.InsertNextCell(vtk.VTK_HEXAHEDRON, ids)
    bad = 0
    for col, setter in [('scaled_jacobian', 'SetHexQualityMeasureToScaledJacobian'),
                        ('shape', 'SetHexQualityMeasureToShape'),
                        ('condition', 'SetHexQualityMeasureToCondition'),
                        ('jacobian', 'SetHexQualityMeasureToJacobian'),
                        ('volume', 'SetHexQualityMeasureToVolume')]:
        q = vtk.vtkMeshQuality(); q.SetInputData(g); getattr(q, setter)(); q.Update()
        arr = q.GetOutput().GetCellData().GetArray('Quality')
        for c in range(len(hexes)):
            if arr.GetValue(c) != ours[c][col]:
                bad += 1
                if bad <= 5:
                    print('hex %d %s: vtk %r hexquality %r' % (c + 1, col, arr.GetValue(c), ours[c][col]))
    print('%s: %d hexes, %d differing values' % (path, len(hexes), bad))
    return bad

if len(sys.argv) < 2:
    sys.exit('usage: vtk_crosscheck.py MESH...')
sys.exit(1 if sum(check(p) > 0 for p in sys.argv[1:]) else 0)
