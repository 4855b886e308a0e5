"""Estimators: measurements -> the state guidance and control work from (one module per estimator)."""
