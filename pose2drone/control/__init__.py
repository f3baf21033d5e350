"""Control: PID face following, gesture maneuvers, modes, Kalman smoothing and the safety supervisor."""
