"""The configuration file's sections, one module each: the ground every feature reads.

Nothing here imports a feature package at module level; a section's `build()` asks its
feature for the runtime object it makes (tests/test_layers.py holds this).
"""
