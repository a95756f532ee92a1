#!/usr/bin/python3
"""VTK reference for the hexkit benchmark.

  vtk_quality.py write IN.hexmesh OUT.vtu   binary hexmesh stream -> uncompressed raw appended .vtu
                                             (VTK's fastest file to read)
  vtk_quality.py write-default IN OUT.vtu    the same with the writer's defaults (zlib-compressed,
                                             base64-encoded appended data), as VTK writes it
  vtk_quality.py quality IN.vtu              read with vtkXMLUnstructuredGridReader, compute
                                             vtkMeshQuality scaled Jacobian; prints
                                             "seconds read+quality, cells, min, mean"
"""
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support


def read_hexmesh_binary(path):
    data = open(path, "rb").read()
    pos = 0

    def line():
        nonlocal pos
        end = data.index(b"\n", pos)
        s = data[pos:end].decode()
        pos = end + 1
        return s

    if line() != "hexmesh 1 binary":
        sys.exit("vtk_quality.py: %s: not a binary hexmesh stream" % path)
    n = int(line().split()[3])
    xyz = np.frombuffer(data, dtype="<f8", count=3 * n, offset=pos).reshape(n, 3)
    pos += 24 * n
    m = int(line().split()[3])
    hexes = np.frombuffer(data, dtype="<i4", count=8 * m, offset=pos).reshape(m, 8) - 1
    return xyz, hexes


def write_vtu(src, dst, fastest=True):
    xyz, hexes = read_hexmesh_binary(src)
    pts = vtk.vtkPoints()
    pts.SetData(numpy_support.numpy_to_vtk(np.ascontiguousarray(xyz), deep=1))
    m = hexes.shape[0]
    conn = np.hstack([np.full((m, 1), 8, dtype=np.int64), hexes.astype(np.int64)]).ravel()
    cells = vtk.vtkCellArray()
    cells.SetCells(m, numpy_support.numpy_to_vtkIdTypeArray(conn, deep=1))
    grid = vtk.vtkUnstructuredGrid()
    grid.SetPoints(pts)
    grid.SetCells(vtk.VTK_HEXAHEDRON, cells)
    w = vtk.vtkXMLUnstructuredGridWriter()
    w.SetFileName(dst)
    w.SetInputData(grid)
    if fastest:
        w.SetDataModeToAppended()
        w.EncodeAppendedDataOff()
        w.SetCompressorTypeToNone()
    if not w.Write():
        sys.exit("vtk_quality.py: %s: write failed" % dst)


def quality(path):
    t0 = time.perf_counter()
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    q = vtk.vtkMeshQuality()
    q.SetInputConnection(r.GetOutputPort())
    q.SetHexQualityMeasureToScaledJacobian()
    q.Update()
    t1 = time.perf_counter()
    out = q.GetOutput()
    sj = numpy_support.vtk_to_numpy(out.GetCellData().GetArray("Quality"))
    print("%.6f %d %.17g %.17g" % (t1 - t0, out.GetNumberOfCells(), sj.min(), sj.mean()))


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "write":
        write_vtu(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "write-default":
        write_vtu(sys.argv[2], sys.argv[3], fastest=False)
    elif len(sys.argv) == 3 and sys.argv[1] == "quality":
        quality(sys.argv[2])
    else:
        sys.exit(__doc__)
