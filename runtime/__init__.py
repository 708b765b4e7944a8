"""enigma_runtime: the moderngl runtime that executes a manifest. Never imports the compiler stages."""
