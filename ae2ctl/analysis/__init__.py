"""Analyses of the airplane and the loop: trims, zero dynamics, the model as a plant, the benchmark."""
