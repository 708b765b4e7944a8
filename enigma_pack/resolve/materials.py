"""Turn block/item/entity.properties entries into the material-ID table (block rules, layers, items, entities).

Iris semantics (``IdMap.java``, ``BlockEntry.java``):

* Keys are ``block.<int>`` / ``item.<int>`` / ``entity.<int>``; ``layer.<layer>`` in block.properties
  overrides render layers. Other keys are ignored (we warn: in practice such a key is the second
  half of a line whose ``\\`` continuation is missing). A non-integer ID is skipped with a warning.
* A key given twice keeps its first position but takes the later value wholesale (Java
  ``Properties`` as ordered by Iris); ``block.05`` and ``block.5`` are the same ID, also replaced.
* Values split on whitespace runs. Block entries: ``name``, ``ns:name``, ``name:k=v[:k=v]``,
  ``ns:name:k=v[:k=v]``, ``%tag``, ``%ns:tag[:k=v]`` (grammar ``grammars/blockentry.lark``); bare
  names get ``minecraft:``. A malformed ``k=v`` filter is skipped alone. Filters constrain only the
  properties they list.
* A block state goes to the **first** ID that claims it, in key order; tag entries never override
  plain entries. A later overlapping claim gets a warning.
* item/entity entries are plain names (a ``k=v`` filter is skipped with a warning); a name listed
  under several IDs takes the **last** one.
* Without block.properties the built-in legacy numeric map is used.

Deliberate deviations, each with a warning where it changes anything:

* :func:`fixup_block_text` does only the first of Iris's two textual fix-ups (joining a ``\\``
  continuation across blank lines) and keeps the line count, so spans stay right. The second one
  (``\\S *block\\.`` → newline, which splits ``…stone block.2=dirt`` onto a new line *and drops the
  character before the spaces*) cannot keep the line count, so it happens here instead: a token
  ``block.<id>=…`` inside any value starts a new entry, exactly where Iris would split, without
  dropping a character, and also when the stray key follows a mistaken ``\\`` continuation (Iris
  would read it as a block named ``block.2=dirt``).
* A filter value may list alternatives, ``axis=x,z`` (OptiFine's form); Iris compares the whole text.
* Unknown block names and state properties cannot be checked without the game's registry and are
  kept; :data:`VANILLA_TAGS` is a small built-in tag table used only by :meth:`MaterialTable.lookup_block`.
"""

from __future__ import annotations

import difflib
import functools
import re
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

from lark import Lark
from lark.exceptions import UnexpectedInput

from ..core.diagnostics import Diagnostics, Span
from ..parse.ast import PropEntry
from ..parse.expr import span_in_value
from ..parse.grammars import open_grammar

__all__ = [
    "LAYERS",
    "LEGACY_BLOCK_IDS",
    "VANILLA_TAGS",
    "BlockRule",
    "MaterialTable",
    "build_material_table",
    "fixup_block_text",
]

#: Render layers a ``layer.<name>`` key may name.
LAYERS = ("solid", "cutout", "cutout_mipped", "translucent")

_COLORS = (
    "white orange magenta light_blue yellow lime pink gray light_gray cyan purple blue brown green red black"
).split()
_WOODS = "oak spruce birch jungle acacia dark_oak mangrove cherry".split()

#: The numeric IDs of pre-1.13 Minecraft, used when a pack has no block.properties. Our own table of
#: the classic IDs packs still test for. Water and lava get their "still" IDs (9, 11) for every state:
#: modern block states no longer tell flowing from still the way packs expect.
LEGACY_BLOCK_IDS: tuple[tuple[int, tuple[str, ...]], ...] = (
    (1, ("stone", "granite", "diorite", "andesite")),
    (2, ("grass_block",)),
    (3, ("dirt", "coarse_dirt", "podzol")),
    (4, ("cobblestone",)),
    (5, tuple(f"{w}_planks" for w in _WOODS)),
    (6, tuple(f"{w}_sapling" for w in _WOODS if w not in ("mangrove",))),
    (7, ("bedrock",)),
    (9, ("water",)),
    (11, ("lava",)),
    (12, ("sand", "red_sand")),
    (13, ("gravel",)),
    (14, ("gold_ore",)),
    (15, ("iron_ore",)),
    (16, ("coal_ore",)),
    (17, tuple(f"{w}_log" for w in _WOODS)),
    (18, tuple(f"{w}_leaves" for w in _WOODS) + ("azalea_leaves", "flowering_azalea_leaves")),
    (20, ("glass",)),
    (24, ("sandstone",)),
    (31, ("short_grass", "grass", "fern", "dead_bush", "seagrass", "sweet_berry_bush")),
    (35, tuple(f"{c}_wool" for c in _COLORS)),
    (37, ("dandelion",)),
    (38, ("poppy", "blue_orchid", "allium", "azure_bluet", "red_tulip", "orange_tulip", "white_tulip",
          "pink_tulip", "oxeye_daisy", "cornflower", "lily_of_the_valley", "wither_rose")),
    (41, ("gold_block",)),
    (42, ("iron_block",)),
    (50, ("torch", "wall_torch")),
    (51, ("fire",)),
    (56, ("diamond_ore",)),
    (57, ("diamond_block",)),
    (59, ("wheat", "carrots", "potatoes", "beetroots")),
    (78, ("snow",)),
    (79, ("ice",)),
    (80, ("snow_block",)),
    (81, ("cactus",)),
    (83, ("sugar_cane",)),
    (89, ("glowstone",)),
    (95, tuple(f"{c}_stained_glass" for c in _COLORS)),
    (102, ("glass_pane",)),
    (106, ("vine",)),
    (111, ("lily_pad",)),
    (124, ("redstone_lamp",)),
    (160, tuple(f"{c}_stained_glass_pane" for c in _COLORS)),
    (174, ("packed_ice",)),
    (175, ("sunflower", "lilac", "tall_grass", "large_fern", "rose_bush", "peony", "tall_seagrass")),
)

#: A few vanilla block tags (``%minecraft:leaves`` …), enough for the built-in scene's blocks.
VANILLA_TAGS: dict[str, frozenset[str]] = {
    "minecraft:leaves": frozenset(
        [f"minecraft:{w}_leaves" for w in _WOODS]
        + ["minecraft:azalea_leaves", "minecraft:flowering_azalea_leaves"]
    ),
    "minecraft:logs": frozenset(f"minecraft:{w}_{part}" for w in _WOODS for part in ("log", "wood")),
    "minecraft:planks": frozenset(f"minecraft:{w}_planks" for w in _WOODS),
    "minecraft:saplings": frozenset(f"minecraft:{w}_sapling" for w in _WOODS if w != "mangrove"),
    "minecraft:wool": frozenset(f"minecraft:{c}_wool" for c in _COLORS),
    "minecraft:sand": frozenset(["minecraft:sand", "minecraft:red_sand", "minecraft:suspicious_sand"]),
    "minecraft:ice": frozenset(
        ["minecraft:ice", "minecraft:packed_ice", "minecraft:blue_ice", "minecraft:frosted_ice"]
    ),
    "minecraft:small_flowers": frozenset(
        f"minecraft:{n}" for n in ("dandelion", "poppy", "blue_orchid", "allium", "azure_bluet",
                                   "red_tulip", "orange_tulip", "white_tulip", "pink_tulip",
                                   "oxeye_daisy", "cornflower", "lily_of_the_valley", "wither_rose")
    ),
    "minecraft:crops": frozenset(
        f"minecraft:{n}" for n in ("wheat", "carrots", "potatoes", "beetroots")
    ),
}

_TOKEN = re.compile(r"\S+")
_INT_KEY = re.compile(r"[+-]?[0-9]+")
_INT_MIN, _INT_MAX = -(2**31), 2**31 - 1


@functools.lru_cache(maxsize=1)
def _parser() -> Lark:
    return open_grammar("blockentry", parser="lalr", propagate_positions=True
    )


@dataclass(frozen=True, slots=True)
class BlockRule:
    """One block (or block tag) entry of a ``block.<id>`` line.

    Attributes:
        id: The material ID.
        namespace: ``minecraft`` for bare names.
        name: The block (or tag) name.
        states: ``(property, value)`` filters, sorted; a value may list alternatives ``x,z``.
        is_tag: True for ``%tag`` entries.
        span: The entry in the properties file.
    """

    id: int
    namespace: str
    name: str
    states: tuple[tuple[str, str], ...]
    is_tag: bool
    span: Span

    @property
    def block(self) -> str:
        return f"{self.namespace}:{self.name}"

    def matches_state(self, state: Mapping[str, str]) -> bool:
        """Whether every filter is met; a property missing from ``state`` fails its filter."""
        return all(state.get(k) in v.split(",") for k, v in self.states)

    def text(self) -> str:
        return ("%" if self.is_tag else "") + self.block + "".join(f":{k}={v}" for k, v in self.states)


@dataclass(frozen=True, slots=True)
class MaterialTable:
    """Block, item and entity IDs of a pack.

    Attributes:
        blocks: Block rules in claim order (ID keys in properties order, entries in value order).
        layers: ``ns:name`` → render layer (``solid cutout cutout_mipped translucent``).
        items: ``ns:name`` → item ID.
        entities: ``ns:name`` → entity ID.
        legacy: True when the built-in legacy map stands in for a missing block.properties.
    """

    blocks: tuple[BlockRule, ...] = ()
    layers: dict[str, str] = field(default_factory=dict)
    items: dict[str, int] = field(default_factory=dict)
    entities: dict[str, int] = field(default_factory=dict)
    legacy: bool = False
    _by_block: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        index: dict[str, list[BlockRule]] = {}
        for rule in self.blocks:
            if not rule.is_tag:
                index.setdefault(rule.block, []).append(rule)
        object.__setattr__(self, "_by_block", index)

    def lookup_block(self, name: str, state: Mapping[str, str] | None = None) -> int:
        """The ID of a block state, or -1 when unmapped.

        Plain entries are tried first, in claim order, then tag entries (resolved through
        :data:`VANILLA_TAGS`); the first match wins.

        Examples:
            >>> t = MaterialTable((BlockRule(7, "minecraft", "stone", (), False, Span("b")),))
            >>> t.lookup_block("stone"), t.lookup_block("minecraft:dirt")
            (7, -1)
        """
        state = state or {}
        block = name if ":" in name else f"minecraft:{name}"
        for rule in self._by_block.get(block, ()):
            if rule.matches_state(state):
                return rule.id
        for rule in self.blocks:
            if rule.is_tag and block in VANILLA_TAGS.get(rule.block, ()) and rule.matches_state(state):
                return rule.id
        return -1

    def to_json(self) -> dict:
        """Deterministic manifest form: rules keep claim order, the maps are sorted."""
        return {
            "legacy": self.legacy,
            "blocks": [
                {"id": r.id, "block": r.block, "states": dict(r.states), "tag": r.is_tag}
                for r in self.blocks
            ],
            "layers": dict(sorted(self.layers.items())),
            "items": dict(sorted(self.items.items())),
            "entities": dict(sorted(self.entities.items())),
        }


# -- text fix-up ---------------------------------------------------------------------------------

_CONTINUED_OVER_BLANKS = re.compile(r"\\(\r\n|\n)((?:[^\S\r\n]*(?:\r\n|\n))+)")


def fixup_block_text(text: str) -> str:
    """Iris's fix-up of a ``\\`` continuation followed by blank lines, keeping the line count.

    Iris replaces ``\\`` + newline + blank lines by one space, so the value continues after the blank
    lines (``Properties`` alone would end it at the first blank line). We turn each of those blank
    lines into a lone ``\\`` instead: the value is the same list of words and every later line keeps
    its number. (Iris's second fix-up is applied by :func:`build_material_table`; see the module
    docstring.)

    Examples:
        >>> fixup_block_text("block.1=a \\\\\\n\\n  \\nb\\n")
        'block.1=a \\\\\\n\\\\\\n\\\\\\nb\\n'
    """

    def keep_lines(match: re.Match) -> str:
        blanks = re.findall(r"\r\n|\n", match.group(2))
        return "\\" + match.group(1) + "".join("\\" + nl for nl in blanks)

    return _CONTINUED_OVER_BLANKS.sub(keep_lines, text)


# -- entries -------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Piece:
    """One whitespace-free token of a value, with its span."""

    text: str
    span: Span


@dataclass(slots=True)
class _Line:
    """A logical ``key=value`` after splitting embedded keys: the key and its value tokens."""

    key: str
    key_span: Span
    pieces: list[_Piece]


def _split_embedded(entries: Sequence[PropEntry], prefix: str, diags: Diagnostics) -> list[_Line]:
    """Entries as lines, a ``<prefix><id>=…`` token inside a value starting a new line."""
    lines: list[_Line] = []
    embedded = re.compile(re.escape(prefix) + r"[^=\s]*=")
    for entry in entries:
        line = _Line(entry.key, entry.key_span, [])
        lines.append(line)
        for match in _TOKEN.finditer(entry.value):
            text = match.group()
            span = span_in_value(entry.value_span, match.start(), match.end())
            head = embedded.match(text)
            if head is None:
                line.pieces.append(_Piece(text, span))
                continue
            key = text[: head.end() - 1]
            diags.emit(
                "EP147", span,
                f"`{key}=` inside the value of `{line.key}` starts a new entry",
                help=f"Put `{key}=` at the start of its own line",
            )
            line = _Line(key, span_in_value(entry.value_span, match.start(), match.start() + len(key)), [])
            lines.append(line)
            rest = text[head.end():]
            if rest:
                rest_span = span_in_value(entry.value_span, match.start() + head.end(), match.end())
                line.pieces.append(_Piece(rest, rest_span))
    return lines


def _by_id(
    lines: Iterable[_Line], prefix: str, diags: Diagnostics, extra_prefixes: tuple[str, ...] = ()
) -> tuple[dict[int, _Line], list[_Line]]:
    """``{id: line}`` in first-occurrence order, later duplicates replacing values; plus the lines
    whose key has one of ``extra_prefixes`` (also de-duplicated)."""
    ids: dict[int, _Line] = {}
    extra: dict[str, _Line] = {}
    for line in lines:
        if extra_prefixes and line.key.startswith(extra_prefixes):
            if line.key in extra:
                _replaced(extra[line.key], line, diags)
                extra[line.key] = _Line(line.key, extra[line.key].key_span, line.pieces)
            else:
                extra[line.key] = line
            continue
        if not line.key.startswith(prefix):
            diags.emit(
                "EP147", line.key_span,
                f"`{line.key}` is not a `{prefix}<id>` key; the line is ignored",
                help="If this line continues the previous entry, end the previous line with `\\`",
            )
            continue
        suffix = line.key[len(prefix):]
        if not _INT_KEY.fullmatch(suffix) or not _INT_MIN <= int(suffix) <= _INT_MAX:
            diags.emit(
                "EP143", line.key_span, f"`{line.key}` does not end in an integer ID; the line is ignored",
                help=f"Write the key as `{prefix}<integer>`",
            )
            continue
        number = int(suffix)
        if number < 0:
            diags.emit(
                "EP149", line.key_span, f"Negative ID `{line.key}`",
                help="Use IDs of 0 or more; -1 is what unmapped blocks read",
            )
        if number in ids:
            _replaced(ids[number], line, diags)
            ids[number] = _Line(line.key, ids[number].key_span, line.pieces)
        else:
            ids[number] = line
    return ids, list(extra.values())


def _replaced(first: _Line, later: _Line, diags: Diagnostics) -> None:
    same = "" if first.key == later.key else f" (as `{first.key}`)"
    diags.emit(
        "EP141", later.key_span,
        f"`{later.key}` is defined again{same}; this line replaces line {first.key_span.line} entirely",
        notes=[f"first defined at {first.key_span}"],
        help="Merge the two lines into one",
    )


@dataclass(frozen=True, slots=True)
class _Entry:
    is_tag: bool
    namespace: str
    name: str
    states: tuple[tuple[str, str], ...]
    extra: tuple[_Piece, ...]  # segments after the name (state filters), for item/layer checks


def _segment(piece: _Piece, text: str, start: int) -> _Piece:
    return _Piece(text, span_in_value(piece.span, start, start + len(text)))


# Text the entry grammar accepts: an optional leading `%`, then segments and colons (no blank, no
# other `%`). Such an entry's segments are its `:`-split pieces, found here without a parse (a
# large pack's block.properties has thousands); anything else goes to the grammar, errors included.
_PLAIN_ENTRY_RE = re.compile(r"%?[^%\s]*")


def _segments(piece: _Piece, diags: Diagnostics) -> tuple[bool, list[_Piece]] | None:
    if not _PLAIN_ENTRY_RE.fullmatch(piece.text):
        return _segments_parsed(piece, diags)
    text = piece.text
    is_tag = text.startswith("%")
    pos = 1 if is_tag else 0
    segments = []
    for part in text[pos:].split(":"):
        segments.append(_segment(piece, part, pos))
        pos += len(part) + 1
    return is_tag, _drop_trailing_empty(segments)


def _drop_trailing_empty(segments: list[_Piece]) -> list[_Piece]:
    while len(segments) > 1 and not segments[-1].text:
        segments.pop()  # Java's split drops trailing empty strings
    return segments


def _segments_parsed(piece: _Piece, diags: Diagnostics) -> tuple[bool, list[_Piece]] | None:
    """:func:`_segments` through ``grammars/blockentry.lark`` (malformed entries: EP140)."""
    try:
        tree = _parser().parse(piece.text)
    except UnexpectedInput as exc:
        diags.emit(
            "EP140", span_in_value(piece.span, exc.pos_in_stream, exc.pos_in_stream + 1),
            f"Malformed entry `{piece.text}` is skipped",
            help="Write `name`, `namespace:name` or `name:property=value`; `%` may only start a tag",
        )
        return None
    is_tag = False
    segments: list[_Piece] = []
    current: tuple[str, int] = ("", 0)
    for token in tree.children:
        if token.type == "TAG":
            is_tag = True
            current = ("", token.end_pos)
        elif token.type == "SEGMENT":
            current = (str(token), token.start_pos)
        else:  # COLON
            segments.append(_segment(piece, *current))
            current = ("", token.end_pos)
    segments.append(_segment(piece, *current))
    return is_tag, _drop_trailing_empty(segments)


def _parse_entry(piece: _Piece, diags: Diagnostics) -> _Entry | None:
    """Split an entry like Iris's ``BlockEntry.parse``; a malformed ``k=v`` is warned and skipped."""
    parsed = _segments(piece, diags)
    if parsed is None:
        return None
    is_tag, segments = parsed
    head = segments[0]
    if not head.text or "=" in head.text:
        diags.emit(
            "EP140", piece.span, f"Malformed entry `{piece.text}` is skipped",
            help="Start the entry with a block name",
        )
        return None
    if len(segments) == 1:
        return _Entry(is_tag, "minecraft", head.text, (), ())
    if "=" in segments[1].text:
        namespace, name, rest = "minecraft", head.text, segments[1:]
    else:
        namespace, name, rest = head.text, segments[1].text, segments[2:]
        if not name:
            diags.emit("EP140", piece.span, f"Malformed entry `{piece.text}` is skipped",
                       help="Write the name after the namespace, `namespace:name`")
            return None
    states: dict[str, str] = {}
    for segment in rest:
        key, eq, value = segment.text.partition("=")
        if not eq or not key or not value or "=" in value:
            diags.emit(
                "EP140", segment.span,
                f"Block state filter `{segment.text}` is not `property=value`; it is skipped",
                help="Write the filter as `property=value`, for example `axis=y`",
            )
            continue
        states[key] = value
    return _Entry(is_tag, namespace, name, tuple(sorted(states.items())), tuple(rest))


# -- blocks --------------------------------------------------------------------------------------


def _overlap(a: BlockRule, b: BlockRule) -> str | None:
    """``"all"`` if every state ``b`` claims is already ``a``'s, ``"some"`` if some are, else None."""
    a_states, b_states = dict(a.states), dict(b.states)
    for key in a_states.keys() & b_states.keys():
        if not set(a_states[key].split(",")) & set(b_states[key].split(",")):
            return None
    covers = all(
        key in b_states and set(b_states[key].split(",")) <= set(value.split(","))
        for key, value in a_states.items()
    )
    return "all" if covers else "some"


def _check_claims(rules: Sequence[BlockRule], diags: Diagnostics) -> None:
    seen: dict[tuple[bool, str], list[BlockRule]] = {}
    for rule in rules:
        earlier = seen.setdefault((rule.is_tag, rule.block), [])
        for first in earlier:
            how = _overlap(first, rule)
            if how is None:
                continue
            what = "Tag" if rule.is_tag else "Block state"
            if first.id == rule.id:
                message = f"`{rule.text()}` is listed twice for ID {rule.id}"
            elif how == "all":
                message = (f"{what} `{rule.text()}` claimed twice; ID {first.id} keeps it, "
                           "so this entry has no effect")
            else:
                message = (f"{what} `{rule.text()}` claimed twice; ID {first.id} keeps the states "
                           "both entries match")
            diags.emit(
                "EP142", rule.span, message,
                notes=[f"first claimed by `{first.text()}` (ID {first.id}) at {first.span}"],
                help="Remove the duplicate or narrow one of the entries with state filters",
            )
            break
        earlier.append(rule)


def _legacy_rules() -> tuple[BlockRule, ...]:
    span = Span("<generated>", 1, 1)
    return tuple(
        BlockRule(number, "minecraft", name, (), False, span)
        for number, names in LEGACY_BLOCK_IDS
        for name in names
    )


def _block_rules(lines: dict[int, _Line], diags: Diagnostics) -> tuple[BlockRule, ...]:
    rules: list[BlockRule] = []
    for number, line in lines.items():
        for piece in line.pieces:
            entry = _parse_entry(piece, diags)
            if entry is not None:
                rules.append(
                    BlockRule(number, entry.namespace, entry.name, entry.states, entry.is_tag, piece.span)
                )
    _check_claims(rules, diags)
    return tuple(rules)


def _layers(lines: Sequence[_Line], diags: Diagnostics) -> dict[str, str]:
    layers: dict[str, str] = {}
    where: dict[str, Span] = {}
    for line in lines:
        layer = line.key[len("layer."):]
        if layer not in LAYERS:
            close = difflib.get_close_matches(layer, LAYERS, n=1)
            diags.emit(
                "EP144", line.key_span, f"Unknown render layer `{layer}`; the line is ignored",
                help=(f"Did you mean `{close[0]}`?" if close
                      else "Use one of `solid cutout cutout_mipped translucent`"),
            )
            continue
        for piece in line.pieces:
            if piece.text.startswith("%"):
                diags.emit(
                    "EP146", piece.span, f"Tag `{piece.text}` cannot set a render layer; it is skipped",
                    help="List the blocks of the tag one by one",
                )
                continue
            name = _plain_name(piece, "render layer", diags)
            if name is None:
                continue
            if name in layers and layers[name] != layer:
                diags.emit(
                    "EP148", piece.span,
                    f"`{name}` is given two render layers; `{layer}` replaces `{layers[name]}`",
                    notes=[f"first given at {where[name]}"],
                )
            layers[name] = layer
            where[name] = piece.span
    return layers


def _plain_name(piece: _Piece, what: str, diags: Diagnostics) -> str | None:
    """``ns:name`` of an entry that may not carry state filters or be a tag."""
    if "=" in piece.text:
        diags.emit(
            "EP145", piece.span,
            f"`{piece.text}` has a state filter, which {what} entries cannot use; it is skipped",
            help="Remove the `:property=value` part",
        )
        return None
    entry = _parse_entry(piece, diags)
    if entry is None:
        return None
    if entry.is_tag:
        diags.emit(
            "EP140", piece.span, f"Tags cannot be used in {what} entries; `{piece.text}` is skipped",
            help="List the names one by one",
        )
        return None
    if entry.extra:
        diags.emit(
            "EP140", piece.span, f"Malformed {what} entry `{piece.text}` is skipped",
            help="Write `name` or `namespace:name`",
        )
        return None
    return f"{entry.namespace}:{entry.name}"


def _name_map(entries: Sequence[PropEntry], prefix: str, what: str, diags: Diagnostics) -> dict[str, int]:
    lines, _ = _by_id(_split_embedded(entries, prefix, diags), prefix, diags)
    names: dict[str, int] = {}
    where: dict[str, Span] = {}
    for number, line in lines.items():
        for piece in line.pieces:
            name = _plain_name(piece, what, diags)
            if name is None:
                continue
            if name in names and names[name] != number:
                diags.emit(
                    "EP148", piece.span,
                    f"`{name}` is listed under IDs {names[name]} and {number}; the last one, {number}, wins",
                    notes=[f"first listed at {where[name]}"],
                )
            names[name] = number
            where[name] = piece.span
    return names


def build_material_table(
    block: Sequence[PropEntry],
    item: Sequence[PropEntry],
    entity: Sequence[PropEntry],
    diags: Diagnostics,
    path_present: bool = True,
) -> MaterialTable:
    """Build the pack's material-ID table.

    Args:
        block: Entries of block.properties in file order (duplicates included).
        item: Entries of item.properties.
        entity: Entries of entity.properties.
        diags: Receives EP140–EP149 warnings.
        path_present: False when the pack has no block.properties: the legacy map is used.

    Returns:
        The table; user errors only drop the entries concerned.
    """
    if path_present:
        lines, layer_lines = _by_id(
            _split_embedded(block, "block.", diags), "block.", diags, extra_prefixes=("layer.",)
        )
        blocks, layers, legacy = _block_rules(lines, diags), _layers(layer_lines, diags), False
    else:
        blocks, layers, legacy = _legacy_rules(), {}, True
    return MaterialTable(
        blocks=blocks,
        layers=layers,
        items=_name_map(item, "item.", "item", diags),
        entities=_name_map(entity, "entity.", "entity", diags),
        legacy=legacy,
    )
