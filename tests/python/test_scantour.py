#!/usr/bin/env python3
"""Tests of the Python module `scantour` (python/, docs/python.md), run by CTest with the
system interpreter: `test_scantour.py CLASS` runs one class (CTest's Python.CLASS).

The module's plans of the bundled nine rooms, from a numpy array and from the file, are compared
with `scantour plan`'s plan.json on the same files, byte for byte.

Environment (CTest sets it): PYTHONPATH (build/python), SCANTOUR_CLI (the command),
SCANTOUR_SOURCE_DIR (the repository), SCANTOUR_TEST_TMP (a scratch folder).
"""

import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import scantour

SOURCE = pathlib.Path(os.environ.get("SCANTOUR_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
CLI = os.environ.get("SCANTOUR_CLI", str(SOURCE / "build" / "bin" / "scantour"))
CLOUD = str(SOURCE / "datasets" / "nine-rooms.ply")
SCENARIO = str(SOURCE / "datasets" / "nine-rooms.scenario.yaml")
EXAMPLE = SOURCE / "python" / "examples" / "qgis_processing.py"


def scratch(name):
    """An empty folder: SCANTOUR_TEST_TMP/NAME (emptied first; the names differ between the
    classes, which CTest may run at once), or a new temporary folder."""
    root = os.environ.get("SCANTOUR_TEST_TMP")
    if not root:
        return tempfile.mkdtemp(prefix=name + "-")
    path = os.path.join(root, name)
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def flow_value(text):
    """A scalar of the bundled scenario files (numbers, true/false, plain text)."""
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def flow_mapping(text):
    """`{a: 1, b: x}` as a dict (the bundled scenarios' flow mappings hold no nesting)."""
    inner = text.strip()[1:-1]
    pairs = (item.split(":", 1) for item in inner.split(",") if item.strip())
    return {k.strip(): flow_value(v.strip()) for k, v in pairs}


def scenario_dict(path):
    """The bundled scenario file as the dict plan() takes (a YAML reader for its shape only:
    `key: scalar`, `key: {flow mapping}`, and `pois:` followed by `- {flow mapping}` lines)."""
    out = {}
    for line in pathlib.Path(path).read_text().splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if line.lstrip().startswith("- "):
            out["pois"].append(flow_mapping(line.lstrip()[2:]))
            continue
        key, value = (part.strip() for part in line.split(":", 1))
        if not value:
            out[key] = []
        elif value.startswith("{"):
            out[key] = flow_mapping(value)
        else:
            out[key] = flow_value(value)
    return out


_cli_plan = {}


def cli_plan():
    """`scantour plan` on the nine rooms: its folder (SCANTOUR_CLI_PLAN, where CTest's fixture
    Python.CliPlansNineRooms wrote it; else planned here, once a process)."""
    if "dir" not in _cli_plan and os.environ.get("SCANTOUR_CLI_PLAN"):
        _cli_plan["dir"] = os.environ["SCANTOUR_CLI_PLAN"]
    if "dir" not in _cli_plan:
        out = scratch("cli")
        subprocess.run([CLI, "--quiet", "plan", CLOUD, "--scenario", SCENARIO, "-o", out,
                        "--overwrite"], check=True)
        _cli_plan["dir"] = out
    return _cli_plan["dir"]


def read_bytes(folder, name):
    return pathlib.Path(folder, name).read_bytes()


class PlansNineRoomsFromNumpyLikeTheCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cli = cli_plan()
        cls.cli_json = json.loads(read_bytes(cls.cli, "plan.json"))
        cls.points = scantour.read_cloud(CLOUD)
        # Named as the CLI names its scan, so that plan.json may be compared whole.
        cls.from_array = scantour.plan(cls.points, SCENARIO, source=CLOUD)

    def test_read_cloud_gives_the_files_points(self):
        self.assertEqual(self.points.dtype, np.float64)
        self.assertEqual(self.points.ndim, 2)
        self.assertEqual(self.points.shape[1], 3)
        self.assertGreater(len(self.points), 1000)
        self.assertTrue(np.isfinite(self.points).all())

    def test_plan_from_an_array_is_the_clis(self):
        p = self.from_array
        c = self.cli_json
        self.assertEqual(p.status, c["status"])
        self.assertEqual(p.tour_status, c["tour_status"])
        self.assertEqual(len(p.stops), len(c["stops"]))
        self.assertGreater(len(p.stops), 0)
        for s, cs in zip(p.stops, c["stops"]):
            self.assertEqual(s.order, cs["order"])
            self.assertAlmostEqual(s.x, cs["x"], delta=1e-9)
            self.assertAlmostEqual(s.y, cs["y"], delta=1e-9)
            self.assertAlmostEqual(s.yaw, cs["arrival_yaw"], delta=1e-9)
            self.assertEqual(s.observes, cs["observes"])
        self.assertAlmostEqual(p.length, c["length"], delta=1e-9)
        self.assertAlmostEqual(p.cost, c["cost"], delta=1e-9)
        self.assertAlmostEqual(p.bound, c["bound"], delta=1e-9)
        self.assertAlmostEqual(p.gap, c["gap"], delta=1e-9)
        self.assertEqual([u.id for u in p.unobserved], [u["id"] for u in c["unobserved"]])
        drive = np.array(c["drive"], dtype=float)
        self.assertEqual(p.drive.shape, drive.shape)
        self.assertTrue(np.allclose(p.drive, drive, rtol=0, atol=1e-9))
        # The whole of plan.json, byte for byte.
        self.assertEqual(p.plan_json().encode(), read_bytes(self.cli, "plan.json"))

    def test_write_writes_the_clis_files(self):
        out = scratch("write")
        names = self.from_array.write(out)
        self.assertIn("plan.json", names)
        for name in ("plan.json", "waypoints.csv", "plan.svg", "plan.png"):
            self.assertEqual(read_bytes(out, name), read_bytes(self.cli, name), name)
        self.from_array.write(out)  # the same bytes again: no error
        pathlib.Path(out, "plan.json").write_text("{}\n")  # another plan there
        with self.assertRaises(OSError) as e:
            self.from_array.write(out)
        self.assertIn("plan.json", str(e.exception))
        self.assertIn("overwrite=True", str(e.exception))
        self.from_array.write(out, overwrite=True)
        self.assertEqual(read_bytes(out, "plan.json"), read_bytes(self.cli, "plan.json"))

    def test_write_draws_map_sheets_when_asked(self):
        out = scratch("sheets")
        names = self.from_array.write(out, sheets=2)
        sheets = ["plan-sheet-r%dc%d.png" % (r, c) for r in (1, 2) for c in (1, 2)]
        for name in ["plan-sheets.png"] + sheets:
            self.assertIn(name, names)
            self.assertTrue(pathlib.Path(out, name).is_file(), name)
        by_size = self.from_array.write(scratch("sheets-by-size"), sheet_size=1000.0)
        self.assertIn("plan-sheet-r1c1.png", by_size)
        self.assertNotIn("plan-sheet-r1c2.png", by_size)
        with self.assertRaises(ValueError):
            self.from_array.write(scratch("sheets-both"), sheets=2, sheet_size=10.0)

    def test_plan_from_the_file_and_a_dict_is_the_clis(self):
        d = scenario_dict(SCENARIO)
        self.assertEqual(len(d["pois"]), self.from_array.pois)
        p = scantour.plan(pathlib.Path(CLOUD), d)
        self.assertEqual(p.plan_json().encode(), read_bytes(self.cli, "plan.json"))

    def test_two_d_pois_take_their_heights_from_the_array_as_from_the_file(self):
        d = scenario_dict(SCENARIO)
        csv = pathlib.Path(scratch("pois"), "pois.csv")
        csv.write_text("id,x,y,z\n" + "".join(f"{q['id']},{q['x']},{q['y']},\n"
                                              for q in d["pois"]))
        from_file = scantour.scenario_yaml(SCENARIO, cloud=CLOUD, pois=csv)
        from_array = scantour.scenario_yaml(d, cloud=self.points, pois=str(csv))
        self.assertEqual(from_array, from_file)
        self.assertIn("SW", from_file)
        with self.assertRaises(ValueError) as e:  # no cloud to take the heights from
            scantour.scenario_yaml(SCENARIO, pois=csv)
        self.assertIn("2-D", str(e.exception))


    def test_a_poi_it_cannot_observe_is_listed_with_its_reason(self):
        d = scenario_dict(SCENARIO)
        d["pois"].append({"id": "UNDER", "x": 22.5, "y": 22.5, "z": -0.15})  # under the floor
        p = scantour.plan(self.points, d)
        self.assertFalse(p.complete)
        self.assertEqual(p.status, "partial")
        self.assertEqual([u.id for u in p.unobserved], ["UNDER"])
        listed = json.loads(p.plan_json())["unobserved"]
        self.assertEqual([(u.reason, u.message) for u in p.unobserved],
                         [(u["reason"], u["message"]) for u in listed])
        self.assertTrue(p.unobserved[0].message)
        # The other POIs are planned as before.
        self.assertEqual([s.observes for s in p.stops],
                         [s["observes"] for s in self.cli_json["stops"]])


class RefusesBadInput(unittest.TestCase):
    def test_a_progress_callback_cancels_and_its_errors_reach_the_caller(self):
        calls = []

        def stop_soon(stage, fraction):
            calls.append((stage, fraction))
            return len(calls) < 2

        with self.assertRaises(RuntimeError) as e:
            scantour.plan(CLOUD, SCENARIO, progress=stop_soon)
        self.assertIn("cancelled", str(e.exception))
        self.assertEqual(len(calls), 2)

        def broken(stage, fraction):
            raise KeyError("from the callback")

        with self.assertRaises(KeyError):
            scantour.plan(CLOUD, SCENARIO, progress=broken)

    def test_a_nan_in_the_array(self):
        points = np.zeros((10, 3))
        points[:, 0] = np.arange(10)
        points[4, 2] = np.nan
        with self.assertRaises(ValueError) as e:
            scantour.plan(points, SCENARIO)
        self.assertIn("NaN", str(e.exception))
        self.assertIn("row 4", str(e.exception))

    def test_an_array_of_the_wrong_shape(self):
        with self.assertRaises(ValueError) as e:
            scantour.plan(np.ones((5, 2)), SCENARIO)
        self.assertIn("(N, 3)", str(e.exception))
        self.assertIn("(5, 2)", str(e.exception))
        with self.assertRaises(ValueError):
            scantour.plan(np.ones((0, 3)), SCENARIO)
        with self.assertRaises(TypeError):
            scantour.plan([[1.0, 2.0, 3.0]], SCENARIO)

    def test_a_dict_with_a_bad_key(self):
        d = scenario_dict(SCENARIO)
        d["vehicle"]["wheels"] = 4
        with self.assertRaises(ValueError) as e:
            scantour.plan(CLOUD, d)
        message = str(e.exception)
        self.assertIn("vehicle.wheels", message)
        self.assertIn("unknown key", message)
        self.assertTrue(message.startswith("scenario (dict): "), message)

    def test_a_dict_with_a_bad_value(self):
        d = scenario_dict(SCENARIO)
        d["sensor"]["max_range"] = -1.0
        with self.assertRaises(ValueError) as e:
            scantour.plan(CLOUD, d)
        self.assertIn("max_range", str(e.exception))

    def test_bad_options(self):
        with self.assertRaises(ValueError) as e:
            scantour.plan(CLOUD, SCENARIO, method="fastest")
        self.assertIn("method", str(e.exception))
        with self.assertRaises(ValueError):
            scantour.plan(CLOUD, SCENARIO, observe="sometimes")
        with self.assertRaises(ValueError):
            scantour.plan(CLOUD, SCENARIO, threads=0)
        with self.assertRaises(ValueError):
            scantour.plan(CLOUD, SCENARIO, time_limit=math.inf)
        with self.assertRaises(TypeError):
            scantour.plan(CLOUD, 42)

    def test_missing_files(self):
        missing = str(pathlib.Path(scratch("missing"), "no.ply"))
        with self.assertRaises((OSError, ValueError)) as e:
            scantour.plan(missing, SCENARIO)
        self.assertIn("no.ply", str(e.exception))
        with self.assertRaises((OSError, ValueError)) as e:
            scantour.read_cloud(missing)
        self.assertIn("no.ply", str(e.exception))


class QgisProcessingExample(unittest.TestCase):
    def test_runs_on_nine_rooms_from_the_command_line_like_the_cli(self):
        d = scenario_dict(SCENARIO)
        work = pathlib.Path(scratch("qgis"))
        pois = work / "pois.csv"
        pois.write_text("id,x,y,z\n" + "".join(f"{q['id']},{q['x']},{q['y']},{q['z']}\n"
                                              for q in d["pois"]))
        v, s, m, st = d["vehicle"], d["sensor"], d["map"], d["start"]
        out = work / "plan"
        subprocess.run([sys.executable, str(EXAMPLE), CLOUD, str(pois), str(out),
                        "--start", f"{st['x']},{st['y']},{st['yaw']}",
                        "--vehicle-length", str(v["length"]), "--vehicle-width", str(v["width"]),
                        "--vehicle-height", str(v["height"]),
                        "--turning-radius", str(v["min_turning_radius"]),
                        "--sensor-height", str(s["height"]), "--sensor-range", str(s["max_range"]),
                        "--resolution", str(m["resolution"]),
                        "--max-ground-slope", str(m["max_ground_slope"]),
                        "--max-step", str(m["max_step"])], check=True)
        got = json.loads(read_bytes(out, "plan.json"))
        want = json.loads(read_bytes(cli_plan(), "plan.json"))
        for key in ("status", "length", "cost", "bound", "stops", "legs", "drive", "unobserved"):
            self.assertEqual(got[key], want[key], key)
        self.assertTrue((out / "plan.png").is_file())


if __name__ == "__main__":
    # `test_scantour.py CLASS [...]`: the CTest of that class; no argument: every class.
    unittest.main(argv=[sys.argv[0]] + sys.argv[1:], verbosity=2)
