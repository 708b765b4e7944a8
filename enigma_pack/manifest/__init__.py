"""Stage 3, manifest: the contract with the runtime (plain data, deterministic JSON, a JSON Schema)."""
