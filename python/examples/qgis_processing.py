#!/usr/bin/env python3
"""scantour as a QGIS processing algorithm: plan a survey drive from a point cloud and a POI layer.

In QGIS, the algorithm is ScantourPlanAlgorithm below: its parameters are those a processing
dialog shows (a point cloud file, a POI vector layer, the start point, the vehicle and the
sensor, an output folder), and process_algorithm() is what processAlgorithm() does. To use it
as a QGIS processing script, derive a QgsProcessingAlgorithm whose initAlgorithm() adds one
QgsProcessingParameter* per entry of PARAMETERS (the `qgis` key names the class) and whose
processAlgorithm() calls process_algorithm() with parameterAsString/-Double of each; feedback
is QGIS's QgsProcessingFeedback, which has the methods the stand-in below has.

Without QGIS it runs from the command line (`qgis_processing.py --help`):

    qgis_processing.py scan.ply pois.gpkg out/ --start 22.5,3 --sensor-range 12

It needs only the scantour module (PYTHONPATH=build/python) and the standard library.
"""

import argparse
import sys

import scantour

# name, QGIS parameter class, description, default (None: required).
PARAMETERS = [
    ("INPUT", "QgsProcessingParameterFile", "Point cloud (PLY, PCD, LAS, XYZ, KITTI .bin)", None),
    ("POIS", "QgsProcessingParameterVectorLayer",
     "Points of interest (GeoPackage, GeoJSON, Shapefile or CSV: id, z, priority, nx ny nz)", None),
    ("START", "QgsProcessingParameterPoint", "Start (x,y[,yaw] in the scan's CRS)", None),
    ("VEHICLE_LENGTH", "QgsProcessingParameterNumber", "Vehicle length (m)", 4.5),
    ("VEHICLE_WIDTH", "QgsProcessingParameterNumber", "Vehicle width (m)", 1.8),
    ("VEHICLE_HEIGHT", "QgsProcessingParameterNumber", "Vehicle height (m)", 1.6),
    ("TURNING_RADIUS", "QgsProcessingParameterNumber", "Smallest turning radius (m)", 5.0),
    ("CAN_REVERSE", "QgsProcessingParameterBoolean", "The vehicle may reverse", True),
    ("SENSOR_HEIGHT", "QgsProcessingParameterNumber", "Scanner height above ground (m)", 2.0),
    ("SENSOR_RANGE", "QgsProcessingParameterNumber", "Scanner range (m)", 30.0),
    ("RESOLUTION", "QgsProcessingParameterNumber", "Map cell size (m)", 0.2),
    ("MAX_GROUND_SLOPE", "QgsProcessingParameterNumber", "Steepest drivable slope (rise/run)",
     0.26),
    ("MAX_STEP", "QgsProcessingParameterNumber", "Highest drivable step (m)", 0.1),
    ("EPSG", "QgsProcessingParameterCrs", "The scan's CRS as an EPSG code (0: the scan's own)", 0),
    ("OBSERVE", "QgsProcessingParameterEnum", "Observe at stops only, or also while driving",
     "stops"),
    ("TIME_LIMIT", "QgsProcessingParameterNumber",
     "Planning time limit (s; 0: scantour plan's default)", 0.0),
    ("SEED", "QgsProcessingParameterNumber", "Seed", 1),
    ("OVERWRITE", "QgsProcessingParameterBoolean", "Replace a plan in the output folder", True),
    ("OUTPUT", "QgsProcessingParameterFolderDestination", "Output folder", None),
]


class Feedback:
    """Stands in for QgsProcessingFeedback outside QGIS."""

    def __init__(self, stream=sys.stderr):
        self.stream = stream
        self.canceled = False
        self._last = -10

    def setProgress(self, percent):  # noqa: N802 (QGIS's spelling)
        if percent >= self._last + 10 or percent >= 100:
            self._last = percent
            self.stream.write(f"{percent:.0f}%\n")

    def pushInfo(self, text):  # noqa: N802
        self.stream.write(text + "\n")

    def isCanceled(self):  # noqa: N802
        return self.canceled


class ScantourPlanAlgorithm:
    """The processing algorithm: name(), displayName(), parameters() and process_algorithm()."""

    def name(self):
        return "scantourplan"

    def displayName(self):  # noqa: N802
        return "Plan a survey drive (scantour)"

    def parameters(self):
        return PARAMETERS

    def scenario(self, p):
        """The scenario dict the parameters make (docs/formats.md: the scenario file's keys)."""
        start = [float(v) for v in str(p["START"]).split(",")]
        if len(start) not in (2, 3):
            raise ValueError("START: give x,y or x,y,yaw")
        s = {
            "format": "scantour-scenario/1",
            "name": "qgis",
            "start": {"x": start[0], "y": start[1], "yaw": start[2] if len(start) == 3 else 0.0},
            "vehicle": {"length": p["VEHICLE_LENGTH"], "width": p["VEHICLE_WIDTH"],
                        "height": p["VEHICLE_HEIGHT"],
                        "min_turning_radius": p["TURNING_RADIUS"],
                        "can_reverse": bool(p["CAN_REVERSE"])},
            "sensor": {"height": p["SENSOR_HEIGHT"], "max_range": p["SENSOR_RANGE"]},
            "map": {"resolution": p["RESOLUTION"], "max_ground_slope": p["MAX_GROUND_SLOPE"],
                    "max_step": p["MAX_STEP"]},
            "observe": p["OBSERVE"],
            "pois": str(p["POIS"]),  # a POI layer, reprojected to the scan's CRS
        }
        if int(p["EPSG"]):
            s["epsg"] = int(p["EPSG"])
        return s

    def process_algorithm(self, parameters, context=None, feedback=None):
        """Plans and writes the plan's files into OUTPUT as `scantour plan -o` does (plan.json,
        waypoints.csv, plan.png, plan.svg; with a CRS also GeoJSON and GPX); returns the
        result dict a processing algorithm returns."""
        feedback = feedback or Feedback()
        p = {name: default for name, _, _, default in PARAMETERS}
        p.update({k: v for k, v in parameters.items() if v is not None})
        missing = [name for name, value in p.items() if value is None]
        if missing:
            raise ValueError("missing parameters: " + ", ".join(missing))

        def progress(stage, fraction):
            feedback.setProgress(100.0 * fraction)
            return not feedback.isCanceled()  # False cancels the plan

        plan = scantour.plan(str(p["INPUT"]), self.scenario(p), seed=int(p["SEED"]),
                             time_limit=float(p["TIME_LIMIT"]) or None, observe=p["OBSERVE"],
                             progress=progress)
        files = plan.write(str(p["OUTPUT"]), overwrite=bool(p["OVERWRITE"]))
        feedback.pushInfo(plan.summary)
        for stop in plan.stops:
            feedback.pushInfo(f"stop {stop.order}: ({stop.x:.2f}, {stop.y:.2f}) observes "
                              + " ".join(stop.observes))
        for u in plan.unobserved:
            feedback.pushInfo(f"unobserved {u.id}: {u.reason}: {u.message}")
        return {"OUTPUT": str(p["OUTPUT"]), "STOPS": len(plan.stops), "LENGTH": plan.length,
                "COMPLETE": plan.complete, "FILES": files}


def run(cloud, pois, output, parameters=None, feedback=None):
    """The algorithm on a point cloud file, a POI layer and an output folder; `parameters` the
    other parameters by their names (START is required)."""
    p = dict(parameters or {})
    p.update({"INPUT": cloud, "POIS": pois, "OUTPUT": output})
    return ScantourPlanAlgorithm().process_algorithm(p, None, feedback)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cloud")
    ap.add_argument("pois")
    ap.add_argument("output")
    for name, _, help_text, default in PARAMETERS:
        if name in ("INPUT", "POIS", "OUTPUT"):
            continue
        flag = "--" + name.lower().replace("_", "-")
        kind = type(default) if default is not None else str
        if kind is bool:
            ap.add_argument(flag, type=lambda t: t.lower() in ("1", "true", "yes"),
                            default=default, help=help_text)
        else:
            ap.add_argument(flag, type=kind, default=default, required=default is None,
                            help=help_text)
    a = ap.parse_args(argv)
    parameters = {name: getattr(a, name.lower()) for name, _, _, _ in PARAMETERS
                  if name not in ("INPUT", "POIS", "OUTPUT")}
    try:
        result = run(a.cloud, a.pois, a.output, parameters)
    except (ValueError, OSError, RuntimeError) as e:
        print(f"qgis_processing.py: {e}", file=sys.stderr)
        return 1
    print(f"wrote {result['OUTPUT']}: {result['STOPS']} stops, {result['LENGTH']:.2f} m"
          + ("" if result["COMPLETE"] else " (partial)"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
