{"start": {"x": 0.5, "y": 1, "yaw": -3.1}, "observe": "stops", "pois": [{"id": "p1", "x": 1, "y": 1, "z": 1}, {"id": 2, "x": 3, "y": 1, "z": 0}]}
