"""VTK baseline for hexquality: convert a binary hexmesh stream to .vtu (once, zlib-compressed
and raw), then time VTK reading each and computing the scaled Jacobian of every hex (wall and
CPU seconds of this process).
usage: quality_vtk.py MESH.hexb OUT.vtu -> "key value" lines (vtk_*_s, vtk_min_sj, vtk_mean_sj)"""
import sys, time
import numpy as np
import vtk
from vtk.util import numpy_support as ns

def read_hexb(path):
    data = open(path, 'rb').read()
    pos = data.index(b'\n') + 1
    out = {}
    while True:
        end = data.index(b'\n', pos)
        head = data[pos:end].decode().split()
        pos = end + 1
        if head[0] == '@end':
            return out
        kw, count, layout = head[0][1:], int(head[3]), head[4]
        if layout == 'text':
            for _ in range(count):
                n = int.from_bytes(data[pos:pos + 4], 'little'); pos += 4 + n
            continue
        k = int(layout[4:]); dt = '<f8' if layout.startswith('f64') else '<i4'
        size = count * k * (8 if dt == '<f8' else 4)
        out[kw] = np.frombuffer(data, dt, count * k, pos).reshape(count, k)
        pos += size

def write_vtu(sec, path, raw):
    pts = vtk.vtkPoints(); pts.SetData(ns.numpy_to_vtk(np.ascontiguousarray(sec['nodes']), deep=1))
    hexes = sec['hexes'].astype(np.int64) - 1
    cells = np.hstack([np.full((len(hexes), 1), 8, np.int64), hexes]).ravel()
    ca = vtk.vtkCellArray(); ca.SetCells(len(hexes), ns.numpy_to_vtkIdTypeArray(cells, deep=1))
    g = vtk.vtkUnstructuredGrid(); g.SetPoints(pts); g.SetCells(vtk.VTK_HEXAHEDRON, ca)
    w = vtk.vtkXMLUnstructuredGridWriter(); w.SetFileName(path); w.SetInputData(g)
    if raw:
        w.SetCompressorTypeToNone(); w.SetDataModeToAppended(); w.EncodeAppendedDataOff()
    w.Write()

def measure(vtu, tag):
    t0, c0 = time.perf_counter(), time.process_time()
    r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(vtu); r.Update()
    t1 = time.perf_counter()
    q = vtk.vtkMeshQuality(); q.SetInputConnection(r.GetOutputPort())
    q.SetHexQualityMeasureToScaledJacobian(); q.Update()
    t2, c2 = time.perf_counter(), time.process_time()
    print('vtk_%s_read_s %.3f' % (tag, t1 - t0))
    print('vtk_%s_scaled_jacobian_s %.3f' % (tag, t2 - t1))
    print('vtk_%s_total_s %.3f' % (tag, t2 - t0))
    print('vtk_%s_total_cpu_s %.3f' % (tag, c2 - c0))
    return ns.vtk_to_numpy(q.GetOutput().GetCellData().GetArray('Quality'))

def main():
    mesh, vtu = sys.argv[1], sys.argv[2]
    sec = read_hexb(mesh)
    write_vtu(sec, vtu, False)
    write_vtu(sec, vtu + '.raw.vtu', True)
    sj = measure(vtu, 'zlib')
    measure(vtu + '.raw.vtu', 'raw')
    print('vtk_min_sj %.17g' % sj.min()); print('vtk_mean_sj %.17g' % sj.mean())

if __name__ == '__main__':
    main()
