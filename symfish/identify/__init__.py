"""Identify a model's hydrodynamic coefficients from marker recordings; predict speeds."""
