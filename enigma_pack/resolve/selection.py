"""What the user selects for a build (a profile, option values, a sub-bundle, a dimension).

Its own light module: the CLI and the build cache's fast path construct and hash a selection without
loading the resolver (lark, networkx), which a build served from the cache never needs.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Selection:
    """What the user selected: a profile, option values, a sub-bundle and a dimension."""

    profile: str | None = None
    defines: dict[str, str] = field(default_factory=dict)
    sub_bundle: str | None = None
    dimension: str | None = None
    use_selection_file: bool = True

    def cache_key(self) -> str:
        """A stable text of every field (defines sorted), for cache keys.

        Examples:
            >>> Selection(defines={"B": "1", "A": "0"}).cache_key() == Selection(defines={"A": "0", "B": "1"}).cache_key()
            True
        """
        return repr((self.profile, sorted((str(k), str(v)) for k, v in self.defines.items()),
                     self.sub_bundle, self.dimension, self.use_selection_file))
