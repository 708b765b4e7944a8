"""Unused-function removal for lint: the runtime's implementation (``enigma_runtime.unused``).

Iris removes unused functions when it loads a program, so the pass lives with the runtime, which
compiles programs the way Iris does; lint compiles the same prepared text through it. The runtime
package's ``__init__`` imports nothing, so this never loads moderngl.
"""

from enigma_runtime.unused import MaskedSource, mask_line, mask_source, remove_unused_functions

__all__ = ["MaskedSource", "mask_line", "mask_source", "remove_unused_functions"]
