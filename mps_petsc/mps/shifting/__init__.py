"""Particle shifting: strategies that keep the particle arrangement regular."""
