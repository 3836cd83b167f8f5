"""Pressure gradient operators."""
