"""The Crazyflie's references: paper 001's trajectories (:mod:`mjatt.controllers.trajectories`)."""

from mjatt.controllers.trajectories import Hover, Square, Step

__all__ = ["REFERENCES"]

#: type → (class, {key: (kind, default)}, required keys)
REFERENCES = {
    "hover": (Hover, {"pos": ("vec3", [0.0, 0.0, 1.0]), "yaw": ("float", 0.0)}, ()),
    "step": (Step, {"start": ("vec3", [0.0, 0.0, 1.0]), "stop": ("vec3", [0.5, 0.5, 1.5]), "t_step": ("nonneg", 1.0),
                    "yaw_start": ("float", 0.0), "yaw_stop": ("float", 0.0)}, ()),
    "square": (Square, {"side": ("pos", 1.0), "altitude": ("float", 1.0), "origin": ("vec2", [0.0, 0.0]),
                        "start": ("nonneg", 2.0), "leg_time": ("pos", 5.0), "hold": ("nonneg", 2.0),
                        "laps": ("int", 1), "profile": ("str", "min_jerk"), "yaw": ("float", 0.0)}, ()),
}
