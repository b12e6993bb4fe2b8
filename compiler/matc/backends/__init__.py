"""Backends: typed, optimised IR to the artifacts users take away."""
