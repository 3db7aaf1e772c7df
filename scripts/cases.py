"""The request bodies the scripts share: the paper's vehicle and example (its Figure 4), a route
through four waypoints with free directions between the first and the last, and a trip through
five targets. Each script adds what it checks (an origin, samples, a wind) to a copy."""

VEHICLE = {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81}
FIGURE4 = {
    "start": {"position": [0, 0, 0], "direction": [0, 1, 0]},
    "goal": {"position": [300, 400, 500], "direction": [0.8270, -0.3678, 0.4252]},
    "vehicle": VEHICLE,
}
ROUTE = {
    "waypoints": [
        {"position": [0, 0, 0], "direction": [1, 0, 0]},
        {"position": [600, 300, 50]},
        {"position": [1200, -200, 100]},
        {"position": [1800, 400, 120], "direction": [0, 1, 0]},
    ],
    "vehicle": VEHICLE,
}
TRIP = {
    "targets": [
        {"position": [0, 0, 0], "direction": [1, 0, 0]},
        {"position": [1200, -200, 100]},
        {"position": [600, 300, 50]},
        {"position": [1800, 400, 120]},
        {"position": [900, 900, 80]},
    ],
    "vehicle": VEHICLE,
}
