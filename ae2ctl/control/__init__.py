"""Controllers: setpoints -> JSBSim inputs (``ndi``: the chapter-3 autopilot; ``hold``: open loop)."""
