"""The simulation: JSBSim adapter (``fdm``), the loop (``loop``), runway frame, log, run directories."""
