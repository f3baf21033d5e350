"""The flight's wiring: the operator app that connects a vehicle, a camera, the HUD and the log and
runs the loop on its threads."""
