"""Analyses of the airplane: trims, zero dynamics, the model as a plant, the on-board model identified from JSBSim."""
