"""The runtime core: the one control loop, the perception pipeline and the records they give out;
the app, the simulator and replay all run it."""
