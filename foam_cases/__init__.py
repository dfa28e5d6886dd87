"""foam_cases package."""
