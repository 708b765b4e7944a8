"""The contract between the compiler and the runtime: the only code both sides import.

Everything here is plain Python (plus PyYAML for the code registry): no lark, no networkx, no GL.

* :mod:`.diagnostics`, :mod:`.severity`, :mod:`.codes` — spans, coded diagnostics and their registry;
* :mod:`.formats` — render-target format names and texel layouts;
* :mod:`.vocabulary` — Iris's names: legacy buffer aliases, program stages;
* :mod:`.expressions` — the custom-uniform function table (names, arities, result rules);
* :mod:`.sourcemap` — flattened-line → pack-line lookup;
* :mod:`.driverlog` — GL driver info-log parsing (Mesa, NVIDIA, AMD dialects);
* :mod:`.glsl` — the one GLSL source preparation that lint and the runtime both compile.
"""
