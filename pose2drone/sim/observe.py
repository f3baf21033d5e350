"""What a 2D pose estimator would report for a 3D person: projection, occlusion, noise, drops."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pose2drone.geometry.camera import PinholeCamera
from pose2drone.sim.kinematics import Person3D
from pose2drone.types import NUM_JOINTS, Joint, Skeleton

FACE = [Joint.NOSE, Joint.R_EYE, Joint.L_EYE]
EARS = [Joint.R_EAR, Joint.L_EAR]
TORSO = [Joint.R_SHOULDER, Joint.L_SHOULDER, Joint.R_HIP, Joint.L_HIP]
LIMBS = [Joint.R_ELBOW, Joint.R_WRIST, Joint.L_ELBOW, Joint.L_WRIST, Joint.R_KNEE, Joint.R_ANKLE, Joint.L_KNEE, Joint.L_ANKLE]
# The face is seen while turned less than this from the camera; an ear while its side is.
FACE_VISIBLE_DEG = 115.0
EAR_VISIBLE_DEG = 110.0
# A limb joint this far behind the torso's mid-plane (past its back), inside its outline, is hidden.
OCCLUSION_DEPTH_M = 0.15
TORSO_HALF_DEPTH_M = 0.12


@dataclass(frozen=True)
class ObservationNoise:
    """joint_noise: pixel noise sigma as a fraction of the person's height in pixels.

    Depth as BlazePose estimates it (None: no depth, as OpenPose): regressed from one image, its z
    errs several times more than its x and y, per joint and for the whole body at once. So each
    joint's depth gets depth_noise (8 times joint_noise: ~7 cm on an adult, a third of an upper
    arm), and the whole skeleton's depth a stretch drawn from depth_scale: on the development
    photos its z spans a forearm up to 4 times the forearm's own length (an arm straight up
    reads as reaching toward the camera), so depth stretched 1-3 times is a mild stand-in."""

    joint_noise: float = 0.005
    drop_probability: float = 0.002
    confidence_range: tuple[float, float] = (0.5, 1.0)
    depth_noise: float | None = 0.04
    depth_scale: tuple[float, float] = (1.0, 3.0)


def _facing_camera(points: np.ndarray, normals: np.ndarray, lens: np.ndarray, limit_deg: float) -> np.ndarray:
    to_lens = lens - points
    cos = np.einsum("ij,ij->i", normals, to_lens) / np.linalg.norm(to_lens, axis=1)
    return cos > np.cos(np.radians(limit_deg))


def visible_joints(person: Person3D, camera: PinholeCamera, camera_points: np.ndarray, pixels: np.ndarray,
                   in_image: np.ndarray) -> np.ndarray:
    lens = camera.pose.position
    seen = in_image.copy()
    seen[FACE] &= _facing_camera(person.joints[FACE], np.tile(person.forward, (3, 1)), lens, FACE_VISIBLE_DEG)
    seen[EARS] &= _facing_camera(person.joints[EARS], np.stack([-person.left, person.left]), lens, EAR_VISIBLE_DEG)
    depth = camera_points[:, 2]
    middle = depth[TORSO].mean()
    pad = camera.intrinsics.focal_px * TORSO_HALF_DEPTH_M / max(middle, 1e-3)
    lo, hi = pixels[TORSO].min(axis=0), pixels[TORSO].max(axis=0)
    limbs = pixels[LIMBS]
    behind = (depth[LIMBS] > middle + OCCLUSION_DEPTH_M) & (limbs[:, 0] > lo[0] - pad) & (limbs[:, 0] < hi[0] + pad)
    behind &= (limbs[:, 1] > lo[1]) & (limbs[:, 1] < hi[1])
    seen[LIMBS] &= ~behind  # the torso outline itself stays: estimators infer it
    return seen


def observe(person: Person3D, camera: PinholeCamera, noise: ObservationNoise, rng: np.random.Generator,
            track_id: int = 0) -> Skeleton:
    camera_points = camera.to_camera(person.joints)
    pixels, in_image = camera.image_points(camera_points)
    seen = visible_joints(person, camera, camera_points, pixels, in_image)
    # Noise scales with the person's size in the image (their height at the neck's depth).
    size_px = camera.intrinsics.focal_px * person.height_m / max(float(camera_points[Joint.NECK, 2]), 1e-3)
    noisy = pixels + rng.normal(0.0, noise.joint_noise * size_px, pixels.shape)
    seen &= rng.random(NUM_JOINTS) >= noise.drop_probability
    confidence = np.where(seen, rng.uniform(*noise.confidence_range, NUM_JOINTS), 0.0)
    # Depth draws from a child stream: the 2D draws, and every figure that reads no depth, stay as they were.
    depth = None if noise.depth_noise is None else estimated_depth(camera_points, camera, size_px, noise,
                                                                   rng.spawn(1)[0])
    return Skeleton(xy=np.where(seen[:, None], noisy, np.nan), confidence=confidence, track_id=track_id, depth=depth)


def estimated_depth(camera_points: np.ndarray, camera: PinholeCamera, size_px: float, noise: ObservationNoise,
                    rng: np.random.Generator) -> np.ndarray:
    """BlazePose's z: each joint's depth from the hips' midpoint in pixels at the hips' distance
    (x's scale there), smaller nearer; the neck the shoulders' midpoint, as coco18.py makes it."""
    depth = camera_points[:, 2]
    hips = depth[[Joint.R_HIP, Joint.L_HIP]].mean()
    px = (depth - hips) * camera.intrinsics.focal_px / max(float(hips), 1e-3)
    px = px * rng.uniform(*noise.depth_scale) + rng.normal(0.0, noise.depth_noise * size_px, NUM_JOINTS)
    px[Joint.NECK] = (px[Joint.R_SHOULDER] + px[Joint.L_SHOULDER]) / 2.0
    return px
