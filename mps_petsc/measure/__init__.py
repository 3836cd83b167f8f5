"""Pressure probes and wave gauges."""
