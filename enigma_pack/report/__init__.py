"""Diagnostics as people and tools read them: concise, full (with source snippets), JSON, GitHub, SARIF."""
