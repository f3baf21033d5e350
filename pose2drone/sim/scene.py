"""Where the camera stands against the person: the paper's rotating protocol at 1-3 m, and
foreshortened views from above and below the shoulders."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pose2drone.geometry.body import BodyParams
from pose2drone.geometry.camera import TELLO, CameraPose, Intrinsics, PinholeCamera
from pose2drone.sim.kinematics import Placement

EYE_HEIGHT = 0.936  # fraction of height


def shoulder_height_m(body: BodyParams) -> float:
    """The shoulders (at the neck's height in the model) of the person standing straight."""
    return sum(body.length_m(s) for s in ("ankle_height", "shin", "thigh", "torso"))


@dataclass(frozen=True)
class ViewSampling:
    """A face-following drone: lens near eye height, looking level or a little down."""

    distance_m: tuple[float, float] = (1.0, 3.0)
    lens_below_eyes_m: tuple[float, float] = (-0.1, 0.1)
    pitch_deg: tuple[float, float] = (0.0, 5.0)
    # The person stands off the optical axis by up to this fraction of the distance.
    off_axis: float = 0.2

    def shot(self, body: BodyParams, rng: np.random.Generator) -> tuple[float, float, CameraPose]:
        """The person's distance ahead of the lens and to its side, and the lens."""
        distance = float(rng.uniform(*self.distance_m))
        lateral = float(rng.uniform(-self.off_axis, self.off_axis)) * distance
        lens_z = EYE_HEIGHT * body.height_m - float(rng.uniform(*self.lens_below_eyes_m))
        return distance, lateral, CameraPose(z=lens_z, pitch_deg=float(rng.uniform(*self.pitch_deg)))


@dataclass(frozen=True)
class ElevatedViews:
    """A drone above or below the shoulders, pitched to look at them: a raised arm or a
    hanging one points along the line of sight and shortens in the image."""

    distance_m: tuple[float, float] = (1.0, 3.0)
    elevation_deg: tuple[float, float] = (-40.0, 40.0)  # of the lens, seen from the shoulders
    off_axis: float = 0.2
    # A drone flies no lower than this: a steep view from below comes closer instead.
    min_lens_m: float = 0.3

    def shot(self, body: BodyParams, rng: np.random.Generator) -> tuple[float, float, CameraPose]:
        elevation = float(rng.uniform(*self.elevation_deg))
        shoulders = shoulder_height_m(body)
        far = self.distance_m[1]
        if elevation < 0.0:
            far = min(far, (shoulders - self.min_lens_m) / math.tan(math.radians(-elevation)))
        distance = float(rng.uniform(self.distance_m[0], max(far, self.distance_m[0])))
        lateral = float(rng.uniform(-self.off_axis, self.off_axis)) * distance
        lens_z = shoulders + distance * math.tan(math.radians(elevation))
        return distance, lateral, CameraPose(z=lens_z, pitch_deg=elevation)


def place_facing(body: BodyParams, heading_offset_deg: float, rng: np.random.Generator,
                 sampling: ViewSampling | ElevatedViews = ViewSampling(),
                 intrinsics: Intrinsics = TELLO) -> tuple[Placement, PinholeCamera]:
    """The person turned `heading_offset_deg` from facing the camera (0 front, ±90 side, 180 back);
    positive turns them counter-clockwise seen from above, which shows the camera their right side."""
    distance, lateral, lens = sampling.shot(body, rng)
    bearing_to_camera = math.degrees(math.atan2(-lateral, -distance))
    placement = Placement(x=distance, y=lateral, heading_deg=bearing_to_camera + heading_offset_deg)
    return placement, PinholeCamera(intrinsics, lens)
