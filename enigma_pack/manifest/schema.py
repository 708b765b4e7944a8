"""The manifest's schema version and its JSON Schema (shipped as ``manifest.schema.json``)."""

from __future__ import annotations

import json
from importlib import resources

from ..core.manifest import SCHEMA_VERSION

__all__ = ["SCHEMA_VERSION", "schema", "validate"]


def schema() -> dict:
    return json.loads(resources.files(__package__).joinpath("manifest.schema.json").read_text(encoding="utf-8"))


def validate(data: dict) -> list[str]:
    """Errors of ``data`` against the JSON Schema (needs the optional ``jsonschema`` package)."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema())
    return [f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in validator.iter_errors(data)]
