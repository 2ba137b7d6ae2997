"""Worlds the rat lives in: kinematic (the NSL-like reference) and physics (MuJoCo)."""
