"""Core: the plain types between the roles, the roles themselves, errors, units, paths."""
