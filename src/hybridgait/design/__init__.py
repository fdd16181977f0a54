"""Gait design: periodic gaits on the hybrid zero dynamics by nonlinear programming."""
