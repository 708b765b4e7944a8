EP140:
  name: malformed-id-map-entry
  severity: warning
  summary: An entry of block/item/entity.properties is malformed and skipped
  what: An entry does not have the form `name`, `namespace:name`, `name:property=value` or `%tag` (an empty name, a stray `%`, a state filter that is not `property=value`, a tag where only names are allowed).
  why: Iris skips such entries (a bad filter alone, the rest of the entry still counts), so the blocks they meant keep another ID or none.
  example: block.10001=oak_log:axis oak_leaves
  fix: Write the filter as `property=value`, e.g. `oak_log:axis=y`.
EP141:
  name: duplicate-id-key
  severity: warning
  summary: An ID key is defined twice and the later line replaces the earlier one
  what: The same `block.<id>` (also `block.05` next to `block.5`), `item.<id>`, `entity.<id>` or `layer.<layer>` key appears on two lines.
  why: Properties keep one value per key, so every entry of the first line is lost, which is rarely intended.
  example: |-
    block.10001=oak_leaves
    block.10001=birch_leaves
  fix: Merge both lists into one line (continue it with `\` if it gets long).
EP142:
  name: block-state-claimed-twice
  severity: warning
  summary: A block state is claimed by two entries; the first claim wins
  what: Two entries of block.properties match the same block states (the same block without filters, or filters that overlap).
  why: Iris gives each block state to the first ID that claims it, in file order, so the later entry has no effect for those states.
  example: |-
    block.10001=oak_leaves
    block.10002=oak_leaves
  fix: Remove the duplicate, or narrow the entries with state filters so they do not overlap.
EP143:
  name: invalid-id-key
  severity: warning
  summary: An ID key does not end in an integer
  what: A key starts with `block.`, `item.` or `entity.` but the rest is not a (32-bit) integer.
  why: Iris skips the line; its blocks stay unmapped.
  example: block.water=water flowing_water
  fix: Use a number, e.g. `block.10008=water`.
EP144:
  name: unknown-render-layer
  severity: warning
  summary: A `layer.*` key names an unknown render layer
  what: The part after `layer.` is not one of `solid`, `cutout`, `cutout_mipped`, `translucent`.
  why: Iris ignores the line, so the blocks keep their vanilla layer.
  example: layer.transparent=glass
  fix: Use one of `solid cutout cutout_mipped translucent`.
EP145:
  name: state-filter-not-supported
  severity: warning
  summary: An item, entity or render-layer entry has a state filter
  what: An entry of item.properties, entity.properties or a `layer.*` line contains `=`; these maps take plain names only.
  why: Iris skips such entries.
  example: item.20001=torch:lit=true
  fix: Remove the `:property=value` part.
EP146:
  name: tag-in-render-layer
  severity: warning
  summary: A `layer.*` line lists a block tag
  what: An entry of a render-layer line starts with `%`.
  why: Iris rejects tags in the render layer map (it logs a fatal message and skips the entry).
  example: layer.cutout=%minecraft:leaves
  fix: List the blocks one by one.
EP147:
  name: missing-line-break
  severity: warning
  summary: A line of an ID map looks like a missing `\` continuation or line break
  what: A key that is not an ID key (typically a block name at the start of a line, because the previous line does not end with `\`), or a `block.<id>=` inside another entry's value (a missing line break, or a `\` left at the end of a line).
  why: Iris ignores keys that are not ID keys, so the names on that line silently stay unmapped; an embedded `block.<id>=` starts a new entry (Iris splits the text there).
  example: |-
    block.10001=oak_leaves birch_leaves
        spruce_leaves
  fix: End the previous line with `\` to continue it, or put each `block.<id>=` on its own line.
EP148:
  name: name-mapped-twice
  severity: warning
  summary: An item, entity or render-layer name is listed twice with different values
  what: A name appears under two item/entity IDs or two render layers.
  why: For these maps the last one wins (unlike blocks, where the first claim wins), which surprises authors used to block.properties.
  example: |-
    item.1=diamond_sword
    item.2=diamond_sword
  fix: Keep the name under one ID only.
EP149:
  name: negative-material-id
  severity: warning
  summary: An ID map uses a negative ID
  what: The integer after `block.`, `item.` or `entity.` is below 0.
  why: Shaders read -1 for unmapped blocks, so negative IDs are easily confused with "no ID".
  example: block.-2=stone
  fix: Use IDs of 0 or more.
