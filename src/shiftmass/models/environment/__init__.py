"""Orbit and environment models: SSO orbits, Earth orientation, NRLMSISE-00, winds, geomagnetic field, tracks."""
