"""Packs shipped with enigma-pack (data): the engine pack and the flagship packs."""
