"""The camera's height above the ground resolves the scale the image leaves open.

A pinhole sees a person of height h at depth d exactly as one of λh at λd, but not from the same
height above the same floor: a body point standing r·h above the ground is seen at a depression
tan β = (c − r·h) / d below the horizon from a camera c above that ground. With a = h/d (the size
the regression reads off the body's shape) and b = 1/d, every anchor seen gives the linear
equation c·b − r·a = tan β, the regression gives a, a registered height h gives h·b − a = 0; their
generalised least squares gives b, hence d. The anchors' errors are correlated (a long shin lifts
the knees, the hips and the neck alike), so they are weighed with their joint covariance: the
low ones (ankles, knees), whose height hardly depends on the person's, then set the scale.
"""

from __future__ import annotations

import numpy as np

from pose2drone.perception.distance.anchors import ANCHORS, FRACTION_COVARIANCE, HEIGHT_FRACTIONS, SWAY_M, GroundView
from pose2drone.perception.distance.features import AVERAGE_HEIGHT_CM
from pose2drone.perception.distance.methods import Estimates, relative_height
from pose2drone.perception.distance.model import DistanceModel

# A pose estimator's error on one joint, as a fraction of the person's height in the image (the
# synthetic set draws 0.5-2%).
JOINT_NOISE = 0.0125
# A registered height against the standing one now (posture, shoes).
HEIGHT_SPREAD = 0.02
# A person the geometry makes shorter or taller than this is not standing on the ground the
# drone measures its height from (a balcony, a table under the drone): the geometry is not used.
PLAUSIBLE_HEIGHT_M = (0.9, 2.3)


def fuse_altitude(average: Estimates, ground: GroundView, height_cm: np.ndarray | float | None = None) -> Estimates:
    """The distance from the regression's estimate for an average-height person (its size a) and
    the anchors against the horizon; NaN rows where the geometry cannot say: no camera height or
    pitch, no anchor seen, or a solution that is no standing person."""
    n = len(average.distance_cm)
    camera, pitch, offsets = ground.camera_height_m, ground.camera_pitch_deg, ground.offsets
    height = np.full(n, np.nan) if height_cm is None else np.broadcast_to(np.asarray(height_cm, dtype=np.float64), n) / 100
    depression = np.tan(np.arctan(offsets) + np.radians(pitch)[:, None])
    seen = np.isfinite(depression)
    usable = (np.isfinite(camera) & (camera > 0) & np.isfinite(pitch) & seen.any(axis=1)
              & np.isfinite(average.distance_cm) & (average.distance_cm > 0) & (average.spread_cm > 0))
    # Rows that cannot be fused get harmless numbers, so that one linear solve serves all.
    seen &= usable[:, None]
    d0 = np.where(usable, average.distance_cm / 100, 1.0)
    a0 = AVERAGE_HEIGHT_CM / 100 / d0
    w0 = 1 / (a0 * np.where(usable, np.log1p(average.spread_cm / average.distance_cm), 1.0)) ** 2
    c = np.where(usable, camera, 1.0)
    t = np.where(seen, depression, 0.0)
    u = np.where(seen, offsets, 0.0)

    # The anchors: rows (−r, c)·(a, b) = t, correlated through the segments they share; an anchor
    # not seen is a zero row of unit variance, outside the correlation.
    design = np.stack([np.where(seen, -HEIGHT_FRACTIONS, 0.0), np.where(seen, c[:, None], 0.0)], axis=2)
    # A joint's pixel noise, through the pitch rotation; the sway as b·t·Δx, b taken as the average person's.
    pixel = JOINT_NOISE * a0[:, None] * (1 + t**2) / (1 + u**2)
    own = np.where(seen, pixel**2 + (t * SWAY_M / d0[:, None]) ** 2, 1.0)
    pair = seen[:, :, None] & seen[:, None, :]
    cov = np.where(pair, a0[:, None, None] ** 2 * FRACTION_COVARIANCE, 0.0) + own[:, :, None] * np.eye(len(ANCHORS))
    weighted = np.linalg.solve(cov, design)  # C⁻¹ A
    normal = np.swapaxes(design, 1, 2) @ weighted
    rhs = np.einsum("nki,nk->ni", weighted, t)
    # The regression: a = a0; a registered height h: h·b − a = 0.
    normal[:, 0, 0] += w0
    rhs[:, 0] += w0 * a0
    known = np.isfinite(height) & (height > 0) & usable
    wh = np.where(known, 1 / (a0 * HEIGHT_SPREAD) ** 2, 0.0)
    h = np.where(known, height, 0.0)
    normal[:, 0, 0] += wh
    normal[:, 0, 1] -= wh * h
    normal[:, 1, 0] -= wh * h
    normal[:, 1, 1] += wh * h**2

    det = normal[:, 0, 0] * normal[:, 1, 1] - normal[:, 0, 1] ** 2
    safe = np.where(det > 0, det, 1.0)
    a = (normal[:, 1, 1] * rhs[:, 0] - normal[:, 0, 1] * rhs[:, 1]) / safe
    b = (normal[:, 0, 0] * rhs[:, 1] - normal[:, 0, 1] * rhs[:, 0]) / safe
    var_b = normal[:, 0, 0] / safe
    standing = (b > 0) & (a > PLAUSIBLE_HEIGHT_M[0] * b) & (a < PLAUSIBLE_HEIGHT_M[1] * b)
    b = np.where(usable & (det > 0) & standing, b, np.nan)
    return Estimates(100 / b, 100 * np.sqrt(var_b) / b**2)


def regression_with_altitude(model: DistanceModel, features: np.ndarray, ground: GroundView,
                             height_cm: np.ndarray | float | None = None) -> tuple[Estimates, np.ndarray]:
    """The fused distance where the geometry gives one, else the regression's own (with the
    height where known); and which rows were fused."""
    average = model.estimate(features)
    # The regression's own with a known height is the average person's scaled by it (methods).
    height = relative_height(np.broadcast_to(np.nan if height_cm is None else height_cm, len(average.distance_cm)))
    own = Estimates(average.distance_cm * height, average.spread_cm * height)
    fused = fuse_altitude(average, ground, height_cm)
    use = np.isfinite(fused.distance_cm)
    return Estimates(np.where(use, fused.distance_cm, own.distance_cm),
                     np.where(use, fused.spread_cm, own.spread_cm)), use
