"""Simulation: a synthetic person (body, posture, kinematics), a pinhole camera and what a pose
estimator would see of them (observe). Typical use:

    person = pose_person(sample_body(rng), gesture_posture(table.entry("Up"), rng), Placement(2, 0, 180))
    skeleton = observe(person, PinholeCamera(), ObservationNoise(), rng)
"""
