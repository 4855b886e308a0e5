"""The air the airplane flies through: mean wind and its shear, turbulence, gusts, a downburst (``wind``)."""
