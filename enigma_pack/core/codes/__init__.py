"""The registry of diagnostic codes, loaded from the YAML files beside this module.

Code bands by stage: EP1xx parse, EP2xx resolve, EP3xx manifest, EP4xx GL/runtime. Each YAML file
holds one area's codes (``pack.yaml``, ``includes.yaml``, …) so areas can grow independently. Every
entry has: ``name`` (kebab-case), ``severity``, ``summary`` and the doc sections ``what``, ``why``,
``example``, ``fix`` shown by ``enigma-pack explain CODE``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources

from ..severity import Severity


@dataclass(frozen=True, slots=True)
class CodeInfo:
    code: str
    name: str
    severity: Severity
    summary: str
    what: str
    why: str
    example: str
    fix: str
    area: str


@functools.lru_cache(maxsize=1)
def registry() -> dict[str, CodeInfo]:
    import yaml  # only when a diagnostic is first looked up (a cached build may never need it)

    # libyaml's loader where PyYAML has it (the registry loads ~10× faster), else the pure-Python one.
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    out: dict[str, CodeInfo] = {}
    folder = resources.files(__name__)
    for entry in sorted(folder.iterdir(), key=lambda p: p.name):
        if not entry.name.endswith(".yaml"):
            continue
        data = yaml.load(entry.read_text(encoding="utf-8"), Loader=loader) or {}
        for code, body in data.items():
            if code in out:
                raise RuntimeError(f"diagnostic code {code} registered twice ({entry.name})")
            out[code] = CodeInfo(
                code=code,
                name=body["name"],
                severity=Severity(body["severity"]),
                summary=body["summary"],
                what=body.get("what", "").strip(),
                why=body.get("why", "").strip(),
                example=body.get("example", "").rstrip(),
                fix=body.get("fix", "").strip(),
                area=entry.name[: -len(".yaml")],
            )
    return out


def lookup(code: str) -> CodeInfo:
    try:
        return registry()[code]
    except KeyError:
        raise KeyError(f"unregistered diagnostic code {code!r}") from None
