// included by a.glsl and b.glsl, spliced once (Enigma include-once)
float half_() { return 0.5; }
