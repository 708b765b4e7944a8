"""Grammar files (data). Located through enigma_pack._paths."""
