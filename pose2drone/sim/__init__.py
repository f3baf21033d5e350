"""Simulation without hardware. The synthetic person, reusable by any issue (its body and the
camera that sees it: pose2drone/geometry):

- posture.py: Posture (ArmPose, LegPose, torso and whole-body pitch) and blend() for motion;
- kinematics.py: pose_person(body, posture, Placement(x, y, heading_deg)) -> Person3D, the 18
  COCO joints in world metres (x, y on the ground, z up); arm_reaching() for a hand on a target;
- gesture_poses.py: gesture_posture(table entry, rng) with natural variation;
- everyday.py: EVERYDAY_POSES (no gesture) and everyday_motion() (a stream of them, blended);
- signals.py: SIGNALS, waving, beckoning and sweeping arms at 0.5-2 Hz (no gesture), and signal_motion();
- observe.py: observe(person, camera, ObservationNoise, rng) -> Skeleton, as a pose estimator
  would report it (out of frame, occluded, noisy, dropped joints are NaN);
- scene.py: place_facing() for the rotating protocol at 1-3 m, or from ElevatedViews (±40°);
- arm_turn.py: arms_toward_camera(), each arm swung toward the camera about the shoulder's vertical;
- drone.py, backend.py: the kinematic drone and SimBackend, the simulator behind the Backend contract.

    person = pose_person(sample_body(rng), gesture_posture(table.entry("Up"), rng), Placement(2, 0, 180))
    skeleton = observe(person, PinholeCamera(), ObservationNoise(), rng)
"""
