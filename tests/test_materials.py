"""Block/item/entity ID maps: entry grammar, first-claim-wins, duplicates, layers, legacy map, fix-ups."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from enigma_pack.core.diagnostics import Diagnostics, Severity, Span
from enigma_pack.parse import properties
from enigma_pack.parse.ast import PropEntry
from enigma_pack.resolve.materials import (
    LEGACY_BLOCK_IDS,
    BlockRule,
    MaterialTable,
    build_material_table,
    fixup_block_text,
)

BLOCK = "shaders/block.properties"
ITEM = "shaders/item.properties"
ENTITY = "shaders/entity.properties"


def entries(text: str, path: str = BLOCK) -> list[PropEntry]:
    """One ``key=value`` per line (enough for these tests), with exact spans."""
    out = []
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        key, sep, rest = line.partition("=")
        if not sep:  # `minecraft:stone` alone: Java properties split at the first `:`
            key, _, rest = line.partition(":")
        indent = len(key) - len(key.lstrip())
        value = rest.lstrip()
        value_col = len(key) + len(sep or ":") + (len(rest) - len(value)) + 1
        out.append(PropEntry(key.strip(), value, Span(path, number, indent + 1), Span(path, number, value_col)))
    return out


def build(block: str = "", item: str = "", entity: str = "", present: bool = True):
    diags = Diagnostics()
    table = build_material_table(
        entries(block), entries(item, ITEM), entries(entity, ENTITY), diags, path_present=present
    )
    return table, diags


def rules(table: MaterialTable) -> list[tuple]:
    return [(r.id, r.block, r.states, r.is_tag) for r in table.blocks]


# --- Iris IdMapTest ------------------------------------------------------------

def test_iris_id_map_vector():
    # The `#if MC_VERSION >= 11300 || MC_VERSION < 11300` branch, as the properties parser hands it
    # over: the `block.37` value continued over three physical lines is one joined entry.
    span = lambda line, col: Span(BLOCK, line, col)  # noqa: E731
    block = [
        PropEntry("layer.translucent", "glass_pane    fence     minecraft:wooden_door", span(2, 1), span(2, 19)),
        PropEntry("layer.solid", "minecraft:oak_leaves", span(3, 1), span(3, 13)),
        PropEntry("layer.cutout", "terrestria:hemlock_leaves", span(4, 1), span(4, 14)),
        PropEntry("layer.cutout_mipped", "grass", span(5, 1), span(5, 21)),
        PropEntry(
            "block.37",
            "red_stained_glass blue_stained_glass    white_stained_glass",
            span(7, 1),
            Span(BLOCK, 7, 10, 9, 22),
        ),
    ]
    diags = Diagnostics()
    table = build_material_table(block, [], [], diags, path_present=True)
    assert len(diags) == 0
    assert table.layers == {
        "minecraft:glass_pane": "translucent",
        "minecraft:fence": "translucent",
        "minecraft:wooden_door": "translucent",
        "minecraft:oak_leaves": "solid",
        "terrestria:hemlock_leaves": "cutout",
        "minecraft:grass": "cutout_mipped",
    }
    assert rules(table) == [
        (37, "minecraft:red_stained_glass", (), False),
        (37, "minecraft:blue_stained_glass", (), False),
        (37, "minecraft:white_stained_glass", (), False),
    ]
    assert not table.legacy
    assert table.lookup_block("stone") == -1  # no legacy entries once block.properties exists
    assert table.lookup_block("minecraft:blue_stained_glass") == 37


# --- entry grammar -----------------------------------------------------------------------------------

@pytest.mark.parametrize(
    "entry,expected",
    [
        ("stone", (1, "minecraft:stone", (), False)),
        ("mod:ore", (1, "mod:ore", (), False)),
        ("oak_log:axis=y", (1, "minecraft:oak_log", (("axis", "y"),), False)),
        ("mod:lamp:lit=true:facing=north", (1, "mod:lamp", (("facing", "north"), ("lit", "true")), False)),
        ("%leaves", (1, "minecraft:leaves", (), True)),
        ("%c:ores:lit=false", (1, "c:ores", (("lit", "false"),), True)),
        ("stone:", (1, "minecraft:stone", (), False)),
    ],
    ids=["name", "ns-name", "name-state", "ns-name-states", "tag", "ns-tag-state", "trailing-colon"],
)
def test_entry_forms(entry, expected):
    table, diags = build(f"block.1={entry}")
    assert rules(table) == [expected]
    assert len(diags) == 0


def test_malformed_filter_is_skipped_alone_with_its_column():
    table, diags = build("block.1=oak_log:axis=y:half stone:a=b=c mod:lamp:lit")
    assert rules(table) == [
        (1, "minecraft:oak_log", (("axis", "y"),), False),
        (1, "minecraft:stone", (), False),
        (1, "mod:lamp", (), False),
    ]
    assert [(d.code, d.span.column) for d in diags] == [("EP140", 24), ("EP140", 35), ("EP140", 50)]
    assert all(d.severity is Severity.WARNING for d in diags)


@pytest.mark.parametrize(
    "entry,column",
    [(":stone", 9), ("a%b", 10), ("stone::x=1", 9), ("k=v", 9)],
    ids=["empty-namespace", "stray-percent", "empty-name", "filter-first"],
)
def test_malformed_entry_is_skipped(entry, column):
    table, diags = build(f"block.1={entry} dirt")
    assert rules(table) == [(1, "minecraft:dirt", (), False)]
    (d,) = list(diags)
    assert (d.code, d.span.column) == ("EP140", column)


# --- claims and lookups ------------------------------------------------------------------------------

def test_first_claim_wins_and_tags_never_override():
    table, diags = build(
        "block.1=stone oak_log:axis=y %leaves\n"
        "block.2=stone oak_log:axis=x,z oak_log\n"
        "block.3=spruce_leaves\n"
    )
    assert table.lookup_block("stone") == 1
    assert table.lookup_block("minecraft:stone") == 1
    assert table.lookup_block("oak_log", {"axis": "y"}) == 1
    assert table.lookup_block("oak_log", {"axis": "z"}) == 2
    assert table.lookup_block("oak_log") == 2  # filters need the property; the plain entry catches it
    assert table.lookup_block("oak_leaves") == 1  # through the tag
    assert table.lookup_block("spruce_leaves") == 3  # a plain entry beats the earlier tag
    assert table.lookup_block("diamond_block") == -1
    claimed = [d for d in diags if d.code == "EP142"]
    assert [(d.span.line, d.span.column) for d in claimed] == [(2, 9), (2, 32)]
    assert "no effect" in claimed[0].message and "1:9" in claimed[0].notes[0]
    assert "states both entries match" in claimed[1].message


def test_non_overlapping_filters_are_not_claimed_twice():
    table, diags = build("block.1=oak_log:axis=y\nblock.2=oak_log:axis=x\nblock.3=wheat:age=7:x=1 wheat:age=6")
    assert len(diags) == 0
    assert table.lookup_block("oak_log", {"axis": "x"}) == 2


def test_same_entry_twice_under_one_id():
    _, diags = build("block.1=stone stone")
    (d,) = list(diags)
    assert d.code == "EP142" and "listed twice" in d.message


def test_duplicate_key_replaces_wholesale_in_first_position():
    table, diags = build("block.5=stone\nblock.6=dirt\nblock.5=gravel\nblock.05=sand\n")
    assert rules(table) == [(5, "minecraft:sand", (), False), (6, "minecraft:dirt", (), False)]
    dupes = [d for d in diags if d.code == "EP141"]
    assert [d.span.line for d in dupes] == [3, 4]
    assert "line 1" in dupes[0].message and "1:1" in dupes[0].notes[0]
    assert table.lookup_block("stone") == -1


@pytest.mark.parametrize(
    "text,code",
    [
        ("block.x=stone", "EP143"),
        ("block.99999999999=stone", "EP143"),
        ("block.-3=stone", "EP149"),
        ("minecraft:stone", "EP147"),
        ("layer.glow=torch", "EP144"),
        ("layer.cutout=%leaves", "EP146"),
        ("layer.cutout=torch:lit=true", "EP145"),
    ],
    ids=["non-integer", "too-large", "negative", "missing-continuation", "unknown-layer", "tag-layer", "layer-state"],
)
def test_block_file_warnings(text, code):
    _, diags = build(text)
    assert [d.code for d in diags] == [code]
    assert next(iter(diags)).severity is Severity.WARNING


def test_unknown_layer_suggests_the_closest():
    _, diags = build("layer.cutout_mip=leaves")
    (d,) = list(diags)
    assert "`cutout_mipped`" in d.help


def test_embedded_key_starts_a_new_entry():
    table, diags = build("block.1=stone block.2=dirt gravel")
    assert rules(table) == [
        (1, "minecraft:stone", (), False),
        (2, "minecraft:dirt", (), False),
        (2, "minecraft:gravel", (), False),
    ]
    (d,) = list(diags)
    assert (d.code, d.span.column) == ("EP147", 15)
    assert table.blocks[1].span.column == 23


# --- items, entities, legacy, JSON ---------------------------------------------------------------------

def test_item_and_entity_maps_last_wins():
    table, diags = build(
        item="item.1=diamond_sword mod:wand torch:lit=true\nitem.2=diamond_sword\n",
        entity="entity.7=zombie minecraft:lightning_bolt\n",
    )
    assert table.items == {"minecraft:diamond_sword": 2, "mod:wand": 1}
    assert table.entities == {"minecraft:zombie": 7, "minecraft:lightning_bolt": 7}
    assert sorted(d.code for d in diags) == ["EP145", "EP148"]


def test_legacy_map_without_block_properties():
    table, diags = build(present=False, item="item.3=stick")
    assert table.legacy and len(diags) == 0
    assert table.lookup_block("stone") == 1
    assert table.lookup_block("grass_block") == 2
    assert table.lookup_block("water", {"level": "3"}) == 9
    assert table.lookup_block("oak_leaves") == 18
    assert table.lookup_block("glowstone") == 89
    assert table.items == {"minecraft:stick": 3}
    assert len({name for _, names in LEGACY_BLOCK_IDS for name in names}) == sum(
        len(names) for _, names in LEGACY_BLOCK_IDS
    )


def test_to_json_is_deterministic_and_keeps_claim_order():
    table, _ = build(
        "layer.translucent=water ice\nblock.9=water\nblock.2=oak_log:axis=y stone\n",
        item="item.2=b\nitem.1=a\n",
    )
    data = table.to_json()
    assert [b["block"] for b in data["blocks"]] == ["minecraft:water", "minecraft:oak_log", "minecraft:stone"]
    assert data["blocks"][1] == {"id": 2, "block": "minecraft:oak_log", "states": {"axis": "y"}, "tag": False}
    assert list(data["layers"]) == ["minecraft:ice", "minecraft:water"]
    assert list(data["items"]) == ["minecraft:a", "minecraft:b"]
    assert json.dumps(data, sort_keys=True) == json.dumps(build(
        "layer.translucent=water ice\nblock.9=water\nblock.2=oak_log:axis=y stone\n",
        item="item.2=b\nitem.1=a\n",
    )[0].to_json(), sort_keys=True)


def test_lookup_on_a_hand_built_table():
    rule = BlockRule(4, "minecraft", "lantern", (("hanging", "false"),), False, Span(BLOCK))
    table = MaterialTable((rule,))
    assert table.lookup_block("lantern", {"hanging": "false", "waterlogged": "true"}) == 4
    assert table.lookup_block("lantern", {"hanging": "true"}) == -1


# --- text fix-up -------------------------------------------------------------------------------------

@pytest.mark.parametrize(
    "text,expected",
    [
        ("block.1=a \\\n\nb\n", "block.1=a \\\n\\\nb\n"),
        ("block.1=a \\\n  \n\t\nb\n", "block.1=a \\\n\\\n\\\nb\n"),
        ("block.1=a \\\r\n\r\nb\r\n", "block.1=a \\\r\n\\\r\nb\r\n"),
        ("block.1=a \\\nb\n\nblock.2=c\n", "block.1=a \\\nb\n\nblock.2=c\n"),
        ("block.1=a b block.2=c\n", "block.1=a b block.2=c\n"),
    ],
    ids=["blank-line", "several-blank-lines", "crlf", "untouched-continuation", "same-line-key-left-for-resolve"],
)
def test_fixup_keeps_line_count(text, expected):
    fixed = fixup_block_text(text)
    assert fixed == expected
    assert fixed.count("\n") == text.count("\n")


def test_fixup_then_properties_continue_over_blank_lines():
    diags = Diagnostics()
    text = fixup_block_text("block.1=stone \\\n\n   dirt\nblock.2=sand\n")
    table = build_material_table(properties.parse_properties(text, BLOCK, diags), [], [], diags)
    assert rules(table) == [
        (1, "minecraft:stone", (), False),
        (1, "minecraft:dirt", (), False),
        (2, "minecraft:sand", (), False),
    ]
    assert table.blocks[2].span.line == 4


_ENTRY_PIECES = ["%", ":", "a", "b", "=", "_", "1", "minecraft", ":x=y", " ", "\t", "é", "\u00a0", ".", "-", "%c:"]


def _split_equals_the_grammar(text: str) -> None:
    from enigma_pack.resolve import materials

    piece = materials._Piece(text, Span("block.properties", 3, 5, 3, 5 + len(text)))
    fast, parsed = Diagnostics(), Diagnostics()
    assert materials._segments(piece, fast) == materials._segments_parsed(piece, parsed)
    assert list(fast) == list(parsed)


@settings(max_examples=1500, deadline=None, derandomize=True, database=None)
@given(st.lists(st.sampled_from(_ENTRY_PIECES), max_size=12).map("".join))
def test_entry_split_without_the_grammar_equals_the_grammar(text):
    # Block entries the shortcut takes (`%`?, segments, colons) and the malformed ones it leaves.
    _split_equals_the_grammar(text)


def test_entry_split_equals_the_grammar_on_test_packs():
    from pathlib import Path

    root = Path(__file__).resolve().parent
    words = {w for f in root.glob("**/block.properties") for line in f.read_text(encoding="utf-8").split("\n")
             for w in line.replace("=", " ").split()}
    assert words
    for w in sorted(words):
        _split_equals_the_grammar(w)
