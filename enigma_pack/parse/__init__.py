"""Stage 1, parse: text → syntax. Lark grammars (``grammars/*.lark``) with spans on every node.

Nothing here follows includes or interprets keys; that is the resolve stage.
"""
