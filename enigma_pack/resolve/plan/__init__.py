"""The pass plan in frame order, the ping-pong flip schedule and the render-target plan; the pack's
custom textures, images and buffers.

Targets are planned from what active programs write or sample, nothing more. Modules:
:mod:`.passes` (the frame's passes and their specs), :mod:`.facts` (what each program's sources say),
:mod:`.flips` (read/write sides), :mod:`.targets` (render targets and settings) and :mod:`.resources`
(textures, images, buffers).
"""

from __future__ import annotations

from .facts import precompute as precompute_facts
from .passes import Plan, likely_programs, load_defaults, plan_passes
from .resources import plan_buffers, plan_images, plan_textures

__all__ = ["Plan", "likely_programs", "load_defaults", "plan_buffers", "plan_images", "plan_passes", "plan_textures", "precompute_facts"]
