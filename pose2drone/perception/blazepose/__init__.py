"""BlazePose (detector + full landmark model) run on LiteRT, written from the model cards' specs."""
