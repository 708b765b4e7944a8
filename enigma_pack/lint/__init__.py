"""Lint a built pack: pack rules, GLSL rules, and compiles through the real GL driver."""
