#!/usr/bin/env bash
# The shortest useful GPU run (a device session with little time left): EnigmaDefault at 1080p,
# HIGH and ULTRA, compute and framebuffer clears, one scene; logs and JSON to $OUT.
set -u
for f in .gl/*.deb; do dpkg -x "$f" /; done; ldconfig
python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target /tmp/site .whl/*.whl || exit 1
ln -sfn "$PWD/runtime" /tmp/site/enigma_runtime
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1 COLUMNS=180 ENIGMA_PACK_NO_CACHE=1
export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$OUT/gpu.txt"
for c in compute framebuffer; do
  timeout 70 python3 -m enigma_pack bench --size 1920x1080 --profile HIGH --profile ULTRA --frames 5 --clear $c \
    --scene runtime/scenes/showcase_noon_water.yaml --json "$OUT/bench_$c.json" --plot "$OUT/bench_$c.png" \
    > "$OUT/bench_$c.log" 2>&1
  tail -45 "$OUT/bench_$c.log"
done
