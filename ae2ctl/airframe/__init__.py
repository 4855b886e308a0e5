"""The airplane: data files, the polynomial family, the aircraft-model interface, the JSBSim file generator."""
