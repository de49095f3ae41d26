#!/usr/bin/env python3
"""The fields file in the tools people use: a `mesoshock run --fields` file read back with meshio
(one snapshot: meshio.read; a --snapshots series: meshio.xdmf.TimeSeriesReader) and h5py, the XDMF
index checked as XML, and the HDF5 root's provenance. With --pvbatch, ParaView's own reader
(pvbatch under xvfb-run) opens the file and its bounds lie in the XY plane."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np

ARGS = None
# The paper's Ni alloy 1 bed, small: 3 x 2 particles at 8 cells per diameter (a second or two).
RUN = ["run", "--material", "ni-alloy-1", "--porosity", "0.4", "--d-min", "0.74", "--d-max", "0.88",
       "--velocity", "0.75", "--particles-across", "3", "--particles-along", "2",
       "--fidelity", "fast", "--no-record"]


def run(d, name, *extra):
    h5 = os.path.join(d, name + ".h5")
    subprocess.run([ARGS.mesoshock] + RUN + ["--fields", h5] + list(extra), check=True,
                   stdout=subprocess.DEVNULL)
    return h5, os.path.join(d, name + ".xdmf")


class FieldsReadersTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.h5, cls.xdmf = run(cls.tmp.name, "one")
        cls.series_h5, cls.series_xdmf = run(cls.tmp.name, "series", "--snapshots", "4")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_xdmf_is_an_unstructured_xy_grid(self):
        root = ET.parse(self.xdmf).getroot()
        grids = root.find("Domain").findall("Grid")
        self.assertEqual(len(grids), 1)
        self.assertEqual(grids[0].get("GridType"), "Uniform")  # what meshio.read takes
        self.assertEqual(grids[0].find("Topology").get("TopologyType"), "Quadrilateral")
        self.assertEqual(grids[0].find("Geometry").get("GeometryType"), "XY")
        self.assertIsNone(grids[0].find("Time"))  # meshio.read refuses it in a lone grid
        text = open(self.xdmf).read()
        self.assertNotIn("CoRectMesh", text)  # the type ParaView puts in the YZ plane
        self.assertNotIn(self.tmp.name, text)  # references relative to the index

    def test_meshio_reads_the_field_as_h5py_does(self):
        m = meshio.read(self.xdmf)
        with h5py.File(self.h5, "r") as f:
            g = f["fields/0000"]
            nx, ny, dx, dy = (g.attrs[k] for k in ("nx", "ny", "dx_m", "dy_m"))
            density = g["density"][()]
            self.assertEqual(density.shape, (ny, nx))
        self.assertEqual(m.points.shape, ((nx + 1) * (ny + 1), 2))
        # The mesh spans nx dx by ny dy, from 0, in x and y (not y and z): to the rounding of
        # a float64 product, 1e-12 relative.
        self.assertAlmostEqual(m.points[:, 0].max() / (nx * dx), 1.0, places=12)
        self.assertAlmostEqual(m.points[:, 1].max() / (ny * dy), 1.0, places=12)
        self.assertEqual(m.points.min(), 0.0)
        self.assertEqual(m.cells[0].type, "quad")
        self.assertEqual(len(m.cells[0].data), nx * ny)
        # Cell j*nx+i is the cell (i, j): its first node is (i dx, j dy), and its value the
        # 2D dataset's [j][i], bit for bit (the /xdmf view maps onto the same bytes).
        got = m.cell_data["density"][0]
        np.testing.assert_array_equal(got, density.ravel())
        k = 2 * nx + 1
        np.testing.assert_allclose(m.points[m.cells[0].data[k][0]], [dx, 2 * dy], rtol=1e-12)
        self.assertIn("material", m.cell_data)

    def test_root_says_what_the_file_is(self):
        with h5py.File(self.h5, "r") as f:
            a = f.attrs
            self.assertIn("version 2", a["format"].decode() if isinstance(a["format"], bytes) else a["format"])
            self.assertGreater(int(a["results_revision"]), 0)
            spec = json.loads(a["spec_json"])
            self.assertEqual(spec["material"]["name"], "ni-alloy-1")
            self.assertEqual(spec["porosity"], 0.4)
            materials = json.loads(a["materials_json"])
            self.assertEqual(len(materials), 1)
            self.assertEqual(materials[0]["name"], "ni-alloy-1")
            self.assertAlmostEqual(materials[0]["rho0_g_cc"], 8.26, places=6)

    def test_snapshots_are_a_time_series(self):
        root = ET.parse(self.series_xdmf).getroot()
        coll = root.find("Domain").find("Grid")
        self.assertEqual((coll.get("GridType"), coll.get("CollectionType")), ("Collection", "Temporal"))
        with h5py.File(self.series_h5, "r") as f:
            times = [f["fields"][k].attrs["time_s"] for k in sorted(f["fields"])]
            last = f["fields"][sorted(f["fields"])[-1]]["density"][()]
        # --snapshots 4: four, evenly spread over the run (the frames they sit on are), the last
        # the end state, whose time is the last profile frame's.
        self.assertEqual(len(times), 4)
        self.assertTrue(all(b > a for a, b in zip(times, times[1:])), times)
        steps = np.diff([0.0] + times)
        self.assertLess(steps.max() / steps.min(), 2.0, times)
        with meshio.xdmf.TimeSeriesReader(self.series_xdmf) as r:
            points, cells = r.read_points_cells()
            self.assertEqual(r.num_steps, 4)
            t, _, cell_data = r.read_data(3)
        self.assertEqual(t, times[-1])
        np.testing.assert_array_equal(cell_data["density"][0], last.ravel())
        # The end state does not depend on the series: the single-snapshot run's field.
        with h5py.File(self.h5, "r") as f:
            np.testing.assert_array_equal(f["fields/0000/density"][()], last)

    @unittest.skipUnless(os.environ.get("MESOSHOCK_PVBATCH"), "no pvbatch (set MESOSHOCK_PVBATCH)")
    def test_paraview_shows_the_field_in_the_xy_plane(self):
        script = os.path.join(self.tmp.name, "pv.py")
        open(script, "w").write(
            "import sys\nfrom paraview.simple import OpenDataFile\n"
            "r = OpenDataFile(sys.argv[1]); r.UpdatePipeline()\n"
            "i = r.GetDataInformation()\n"
            "print('BOUNDS', *i.GetBounds()); print('CELLS', i.GetNumberOfCells())\n")
        out = subprocess.run(["xvfb-run", "-a", os.environ["MESOSHOCK_PVBATCH"], script, self.xdmf],
                             capture_output=True, text=True, timeout=300).stdout
        bounds = [float(v) for v in out.split("BOUNDS")[1].split()[:6]]
        cells = int(out.split("CELLS")[1].split()[0])
        with h5py.File(self.h5, "r") as f:
            g = f["fields/0000"]
            nx, ny, dx = g.attrs["nx"], g.attrs["ny"], g.attrs["dx_m"]
        self.assertAlmostEqual(bounds[1] / (nx * dx), 1.0, places=9)  # x spans the mesh
        self.assertEqual((bounds[4], bounds[5]), (0.0, 0.0))  # flat in z
        self.assertEqual(cells, nx * ny)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesoshock", required=True)
    ARGS, rest = ap.parse_known_args()
    ARGS.mesoshock = os.path.abspath(ARGS.mesoshock)
    unittest.main(argv=[sys.argv[0]] + rest)
