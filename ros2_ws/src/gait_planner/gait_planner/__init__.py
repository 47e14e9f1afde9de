"""Geometric-mechanics core."""
