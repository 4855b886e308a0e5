"""Guidance: the landing path (``path``), its guidance laws (``landing_laws``), the 3-2-1-1 (``sequence_3211``)."""
