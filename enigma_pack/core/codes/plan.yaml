EP247:
  name: blend-for-unwritten-buffer
  severity: warning
  summary: A per-buffer blend or write names a buffer the program does not write
  what: "`blend.<program>.colortexN` is set, but `colortexN` is not in the program's draw buffers (or a shadow program writes a shadow colour buffer that does not exist)."
  why: The override has no effect; usually the draw-buffer list or the key is wrong.
  example: "blend.gbuffers_water.colortex4 = off   with /* RENDERTARGETS: 0,1 */"
  fix: Add the buffer to `RENDERTARGETS` or remove the override.
EP280:
  name: missing-texture
  severity: error
  summary: A custom texture file does not exist
  what: A `texture.<stage>.<name>` or `customTexture.<name>` binding names a file that is not in the pack.
  why: The sampler would read an empty texture in game.
  example: "texture.deferred.3 = textures/cloud-water.png   (file missing)"
  fix: Fix the path (relative to `shaders/`) or add the texture.
EP281:
  name: texture-escapes-root
  severity: error
  summary: A texture path leaves the pack root
  what: The texture path climbs above `shaders/`.
  why: A pack is untrusted input; enigma-pack never reads outside it.
  example: "texture.composite.colortex5 = ../../secret.png"
  fix: Keep textures inside the pack's `shaders/` folder.
EP282:
  name: bad-texture-sidecar
  severity: warning
  summary: A texture sidecar (`.enigmeta` / `.mcmeta`) is malformed
  what: The sidecar is not a mapping, or has an unknown key or value.
  why: The texture falls back to default sampling (linear, repeat, no mipmaps, RGBA8).
  example: "cloud-water.png.enigmeta: filter: bilinear"
  fix: "Use `filter: linear|nearest`, `wrap: repeat|clamp|mirror`, `mipmaps: true|false`, `format: <format name>`."
EP249:
  name: bad-custom-image
  severity: error
  summary: An `image.<name>` line of shaders.properties is malformed
  what: A custom image needs `<sampler|none> <pixelFormat> <internalFormat> <pixelType> <clear> <relative>` and then two screen-size factors (relative) or 1 to 3 sizes in texels; the internal format must be a known one; at most 16 images.
  why: The image is not created, so programs that store to it or sample it read nothing.
  example: image.voxels = voxel_sampler red_integer r16ui unsigned_int true false 128 64
  fix: Give every field, `true`/`false` for clear and relative, and a format such as `r16ui`, `rgba16f` or `r32f`.
EP250:
  name: bad-buffer-object
  severity: warning
  summary: A `bufferObject.<index>` line is malformed, too large, or asks for initial contents
  what: A shader storage buffer takes `<size>` (bytes), `<size> <file>`, or `<size> <relative> <scaleX> <scaleY>` (bytes per pixel of the scaled screen); enigma-pack allows at most 1 GiB and does not load initial contents from a file.
  why: A malformed or oversized buffer is not created, so the programs that use it read zeros; a buffer with a file starts zeroed instead.
  example: bufferObject.0 = 64MB
  fix: Write the size in bytes as a whole number, and the relative form with `true`/`false` and two scales.
