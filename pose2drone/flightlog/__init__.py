"""The flight log: the MCAP writer (Foxglove's schemas), and the tools that read it back: scan,
summary, plot, replay."""
