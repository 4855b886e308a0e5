"""Studies built on the scenarios: the bench against raw JSBSim, the EKF's consistency landings, the aircraft sweep."""
