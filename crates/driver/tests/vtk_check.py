"""Reads an ignis run's VTK files and fields.nc with the real VTK library and compares them
with the values the Rust test read from particles.nc / fields.nc (crates/driver/tests/
outputs/vtk_paraview.rs writes them to EXPECTED.json).

Usage: python vtk_check.py EXPECTED.json

Checks:
- particles.pvd / fields.pvd (parsed as XML; VTK's Python wheel has no PVD reader): one
  DataSet per record, timestep == the record's time, every file exists, no other series
  files in vtk/;
- every .vtu through vtkXMLUnstructuredGridReader: no VTK error or warning, point count ==
  particle_count of the record, one VTK_VERTEX per point, points == (x, y, 0), point-data
  names == the particle variables of particles.nc plus `velocity`, values bit-identical,
  `velocity` == (velocity_x, velocity_y, 0), TimeValue == time;
- every .vti through vtkXMLImageDataReader: nx x ny x 1 cells, cell centres == fields.nc's
  x, y (relative 1e-12), cell-data names == the cell variables of fields.nc plus one vector
  P per pair P_x / P_y, values bit-identical, TimeValue == time;
- fields.nc through vtkNetCDFCFReader, with its default settings (what ParaView's "NetCDF CF
  reader" shows) and with SphericalCoordinates off: the variable names, the time steps, and
  (planar) point coordinates and values of every variable at every time.
Prints one line per check group and "VTK CHECK OK" at the end; exits 1 listing every failure.
"""

import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow, vtkVersion
from vtkmodules.vtkCommonDataModel import VTK_VERTEX
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP
from vtkmodules.vtkIONetCDF import vtkNetCDFCFReader
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLUnstructuredGridReader

FAILURES = []
LOG = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(LOG)
SEEN = 0  # characters of LOG's text already reported


def fail(msg):
    FAILURES.append(msg)


def vtk_messages():
    """VTK errors and warnings since the last call."""
    global SEEN
    text = LOG.GetOutput()
    new, SEEN = text[SEEN:], len(text)
    return new.strip()


def same_bits(got, want):
    got = np.asarray(got, dtype=np.float64)
    want = np.asarray(want, dtype=np.float64)
    return got.shape == want.shape and np.array_equal(got.view(np.uint64), want.view(np.uint64))


def array_names(data):
    return [data.GetArrayName(i) for i in range(data.GetNumberOfArrays())]


def vectors_of(names):
    """P for every pair P_x, P_y (and no field P itself)."""
    return [
        n[:-2] for n in names if n.endswith("_x") and n[:-2] + "_y" in names and n[:-2] not in names
    ]


def read_pvd(path, records, prefix, ext):
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        fail(f"{path}: root is <{root.tag} type={root.get('type')}>, not a VTK Collection")
        return []
    sets = root.findall("./Collection/DataSet")
    if len(sets) != len(records):
        fail(f"{path}: {len(sets)} DataSets, expected {len(records)} (the records of the .nc files)")
    files = []
    for k, (ds, rec) in enumerate(zip(sets, records)):
        t = float(ds.get("timestep"))
        if t != rec["time"]:
            fail(f"{path}: DataSet {k}: timestep {t!r}, expected {rec['time']!r}")
        f = os.path.join(os.path.dirname(path), ds.get("file"))
        if not os.path.isfile(f):
            fail(f"{path}: DataSet {k}: file {f} does not exist")
        files.append(f)
    listed = {os.path.basename(f) for f in files}
    vtk_dir = os.path.join(os.path.dirname(path), "vtk")
    strays = [
        n
        for n in os.listdir(vtk_dir)
        if n.startswith(prefix + "_") and n.endswith("." + ext) and n not in listed
    ]
    if strays:
        fail(f"{vtk_dir}: series files not in {os.path.basename(path)}: {strays}")
    return files


def time_value(ds, path, want):
    fd = ds.GetFieldData().GetArray("TimeValue")
    if fd is None:
        fail(f"{path}: no TimeValue field data")
    elif not same_bits(vtk_to_numpy(fd), [want]):
        fail(f"{path}: TimeValue {vtk_to_numpy(fd)}, expected {want!r}")


def read_xml(reader, path):
    """Reads `path` with a VTK XML reader; its output, or None (a failure noted) if VTK
    reported a problem."""
    reader.SetFileName(path)
    reader.Update()
    msg = vtk_messages()
    if msg:
        fail(f"{path}: VTK reported: {msg}")
        return None
    return reader.GetOutput()


def check_vtu(path, rec, names):
    g = read_xml(vtkXMLUnstructuredGridReader(), path)
    if g is None:
        return
    n = len(rec["particles"]["x"])
    if g.GetNumberOfPoints() != n or g.GetNumberOfCells() != n:
        fail(f"{path}: {g.GetNumberOfPoints()} points / {g.GetNumberOfCells()} cells, expected {n}")
        return
    types = [g.GetCellType(i) for i in range(n)]
    if any(t != VTK_VERTEX for t in types):
        fail(f"{path}: cell types {set(types)}, expected only VTK_VERTEX ({VTK_VERTEX})")
    p = rec["particles"]
    if n:
        pts = vtk_to_numpy(g.GetPoints().GetData())
        if not same_bits(pts, np.column_stack([p["x"], p["y"], np.zeros(n)])):
            fail(f"{path}: point coordinates differ from particles.nc's (x, y, 0)")
    pd = g.GetPointData()
    want_names = names + vectors_of(names)
    got_names = array_names(pd)
    if sorted(got_names) != sorted(want_names):
        fail(f"{path}: point-data arrays {got_names}, expected {want_names}")
        return
    for name in names:
        a = pd.GetArray(name)
        if a.GetNumberOfComponents() != 1 or not same_bits(vtk_to_numpy(a), p[name]):
            fail(f"{path}: `{name}` differs from particles.nc")
    for vec in vectors_of(names):
        a = pd.GetArray(vec)
        want = np.column_stack([p[vec + "_x"], p[vec + "_y"], np.zeros(n)]) if n else np.zeros((0, 3))
        if a.GetNumberOfComponents() != 3 or not same_bits(vtk_to_numpy(a).reshape(-1, 3), want):
            fail(f"{path}: vector `{vec}` differs from ({vec}_x, {vec}_y, 0)")
    time_value(g, path, rec["time"])


def close(got, want, rel=1e-12):
    """Equal within `rel` of the largest magnitude (coordinates computed from origin+spacing)."""
    got, want = np.asarray(got, dtype=np.float64), np.asarray(want, dtype=np.float64)
    if got.shape != want.shape:
        return False
    return bool(np.all(np.abs(got - want) <= rel * np.max(np.abs(want))))


def check_vti(path, rec, names, xc, yc):
    img = read_xml(vtkXMLImageDataReader(), path)
    if img is None:
        return
    nx, ny = len(xc), len(yc)
    dims = img.GetDimensions()
    if tuple(dims) != (nx + 1, ny + 1, 2):
        fail(f"{path}: point dimensions {dims}, expected {(nx + 1, ny + 1, 2)} ({nx} x {ny} x 1 cells)")
        return
    ox, oy, oz = img.GetOrigin()
    dx, dy, dz = img.GetSpacing()
    if not close([ox + (i + 0.5) * dx for i in range(nx)], xc) or not close(
        [oy + (j + 0.5) * dy for j in range(ny)], yc
    ):
        fail(f"{path}: cell centres (origin {img.GetOrigin()}, spacing {img.GetSpacing()}) differ from fields.nc's x, y")
    # One cell thick, its top face at z = 0 (the plane of the particles).
    if not dz > 0.0 or oz + dz != 0.0:
        fail(f"{path}: z origin {oz}, z spacing {dz}: the top face is not at z = 0")
    cd = img.GetCellData()
    want_names = names + vectors_of(names)
    got_names = array_names(cd)
    if sorted(got_names) != sorted(want_names):
        fail(f"{path}: cell-data arrays {got_names}, expected {want_names}")
        return
    f = rec["fields"]
    for name in names:
        a = cd.GetArray(name)
        if a.GetNumberOfComponents() != 1 or not same_bits(vtk_to_numpy(a), f[name]):
            fail(f"{path}: `{name}` differs from fields.nc")
    for vec in vectors_of(names):
        a = cd.GetArray(vec)
        want = np.column_stack([f[vec + "_x"], f[vec + "_y"], np.zeros(nx * ny)])
        if a.GetNumberOfComponents() != 3 or not same_bits(vtk_to_numpy(a).reshape(-1, 3), want):
            fail(f"{path}: vector `{vec}` differs from ({vec}_x, {vec}_y, 0)")
    time_value(img, path, rec["time"])


def check_cf_reader(path, exp, spherical):
    """vtkNetCDFCFReader on fields.nc; `spherical` None keeps the reader's default."""
    label = "default settings" if spherical is None else f"SphericalCoordinates={spherical}"
    r = vtkNetCDFCFReader()
    r.SetFileName(path)
    if spherical is not None:
        r.SetSphericalCoordinates(spherical)
    r.UpdateInformation()
    names = sorted(r.GetVariableArrayName(i) for i in range(r.GetNumberOfVariableArrays()))
    if names != sorted(exp["cell_variables"]):
        fail(f"{path} ({label}): variables {names}, expected {sorted(exp['cell_variables'])}")
    steps = r.GetOutputInformation(0).Get(SDDP.TIME_STEPS())
    times = [rec["time"] for rec in exp["records"]]
    if steps is None or not same_bits(list(steps), times):
        fail(f"{path} ({label}): time steps {steps}, expected {times}")
        return
    nx, ny = len(exp["x"]), len(exp["y"])
    for k, t in enumerate(times):
        r.UpdateTimeStep(t)
        msg = vtk_messages()
        if msg:
            fail(f"{path} ({label}) at t = {t}: VTK reported: {msg}")
            return
        out = r.GetOutput()
        if spherical is None:
            # The default (what ParaView's reader shows unless told otherwise): one cell per
            # grid cell, all variables as cell data.
            data, count = out.GetCellData(), out.GetNumberOfCells()
        else:
            data, count = out.GetPointData(), out.GetNumberOfPoints()
        if count != nx * ny:
            fail(f"{path} ({label}): {count} {'cells' if spherical is None else 'points'}, expected {nx * ny}")
            return
        got = sorted(array_names(data))
        if got != sorted(exp["cell_variables"]):
            fail(f"{path} ({label}) at t = {t}: arrays {got}")
            return
        for name in exp["cell_variables"]:
            if not same_bits(vtk_to_numpy(data.GetArray(name)), exp["records"][k]["fields"][name]):
                fail(f"{path} ({label}) at t = {t}: `{name}` differs from fields.nc")
        if spherical == 0 and k == 0:
            # Planar: the points are the cell centres, x fastest.
            pts = np.array([out.GetPoint(i) for i in range(count)])
            want = np.array([(x, y, 0.0) for y in exp["y"] for x in exp["x"]])
            if not close(pts, want):
                fail(f"{path} ({label}): point coordinates differ from fields.nc's x, y")
    print(f"vtkNetCDFCFReader ({label}): {len(names)} variables, {len(steps)} time steps, {out.GetClassName()}")


def main():
    exp = json.load(open(sys.argv[1]))
    run = exp["run_dir"]
    records = exp["records"]
    print(f"VTK {vtkVersion.GetVTKVersion()}: {len(records)} records in {run}")
    vtus = read_pvd(os.path.join(run, "particles.pvd"), records, "particles", "vtu")
    for path, rec in zip(vtus, records):
        check_vtu(path, rec, exp["particle_variables"])
    print(f"particles: {len(vtus)} .vtu files, {[len(r['particles']['x']) for r in records]} points")
    vtis = read_pvd(os.path.join(run, "fields.pvd"), records, "fields", "vti")
    for path, rec in zip(vtis, records):
        check_vti(path, rec, exp["cell_variables"], exp["x"], exp["y"])
    print(f"fields: {len(vtis)} .vti files, {len(exp['x'])} x {len(exp['y'])} cells")
    nc = os.path.join(run, "fields.nc")
    check_cf_reader(nc, exp, None)
    check_cf_reader(nc, exp, 0)
    if FAILURES:
        print(f"{len(FAILURES)} VTK CHECK FAILURES:")
        for f in FAILURES:
            print("  " + f)
        sys.exit(1)
    print("VTK CHECK OK")


if __name__ == "__main__":
    main()
