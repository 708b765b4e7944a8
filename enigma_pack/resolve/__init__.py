"""Stage 2, resolve: syntax → meaning (include DAG, options, preprocessing, directives, fallbacks, plans).

Must not write files or touch GL.
"""
