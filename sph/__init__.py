"""sph package."""
