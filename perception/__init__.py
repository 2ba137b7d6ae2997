"""Perception: pure functions from sensor arrays (images, range scans) to percepts."""
