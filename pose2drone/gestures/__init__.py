"""Gestures: arm states, the gesture table, temporal stability, and their evaluation."""
