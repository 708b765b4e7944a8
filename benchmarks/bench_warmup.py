"""What the automatic warm-up costs and buys: frames, seconds and the distance of the frame shown
from the truth, for warm-up frames of the game's 1/60 s against longer ones. Prints a table;
asserts nothing.

    python benchmarks/bench_warmup.py PACK [PACK …] [--size 160x90] [--truth-seconds 10]
        [--frame-time 0.25 …]

Per pack: one build, one context. Each policy runs the automatic warm-up on a fresh pipeline
(:func:`enigma_pack.app.render.warm_up`): all frames of 1/60 s (the game's rate); all of a longer
frame time; the longer frames, then frames of 1/60 s until the image settles again (the render's
default). Then one ordinary 1/60 s frame is shown. **The truth** is what a player sees who has
stood there for ``--truth-seconds`` at 60 frames a second: a fresh pipeline renders that many
seconds of 1/60 s frames, timed so that its last frame has the same ``frameTimeCounter`` as the
policy's frame shown (animations in the same phase), and the two are compared by mean |ΔRGB|
(0..255) and LDR-FLIP. A pack with temporal jitter never holds still: the truth's distance to its
own next frame is printed as the floor. The seconds are the warm-up frames' wall time on this
machine (a probe frame drew first, so the shader variants come from Mesa's cache).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    from enigma_pack.app.imagediff import compare
    from enigma_pack.app.options import parse_size
    from enigma_pack.app.render import WARMUP_FRAME_TIME, WARMUP_MAX, load_scene, presented, warm_up
    from enigma_pack.build import build_pack
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_pack.core.manifest import load
    from enigma_runtime.context import create_context
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.uniforms import FRAME_TIME

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("packs", nargs="+", type=Path)
    ap.add_argument("--size", default="160x90")
    ap.add_argument("--truth-seconds", type=float, default=10.0)
    ap.add_argument("--frame-time", type=float, action="append", dest="frame_times")
    a = ap.parse_args(argv)
    size = parse_size(a.size)
    longs = sorted(set(a.frame_times or [WARMUP_FRAME_TIME]))
    policies = [(FRAME_TIME, False)] + [(ft, False) for ft in longs] + [(ft, True) for ft in longs]
    truth_frames = max(1, round(a.truth_seconds / FRAME_TIME))
    scene = load_scene(None, Diagnostics())
    ctx = create_context()
    console = Console(width=140)

    def new_table() -> Table:
        table = Table(title=f"automatic warm-up at {size[0]}x{size[1]} (at most {WARMUP_MAX} frames); "
                            f"truth: {truth_frames} frames of 1/60 s")
        for col in ("pack", "warm-up frames", "frames", "warm-up s", "mean |Δ| vs truth", "FLIP vs truth"):
            table.add_column(col, justify="left" if col in ("pack", "warm-up frames") else "right")
        return table

    for pack in a.packs:
        table = new_table()  # one per pack, printed when it is done: a long run keeps what it measured
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "out"
            if not build_pack(pack, out).ok:
                table.add_row(pack.name, "build failed", "", "", "", "")
                console.print(table)
                continue
            manifest = load(out)
            probe = Pipeline.from_manifest(manifest, out, ctx, size)
            temporal = probe.history_targets()
            if temporal:
                probe.render(scene, read="none")  # first-draw compiles, off every policy's clock
            probe.release()
            if not temporal:
                table.add_row(pack.name, "none needed (no state across frames)", "0", "", "", "")
                console.print(table)
                continue
            first = True
            for ft, finish in policies:
                pipe = Pipeline.from_manifest(manifest, out, ctx, size)
                start = time.perf_counter()
                frames = warm_up(pipe, scene, None, frame_time=ft, finish=finish)
                wall = time.perf_counter() - start
                shown_at = pipe.state.elapsed  # game time of the frame shown, from the first frame
                image = presented(pipe.render(scene))
                pipe.release()
                # The truth's last frame at the same frameTimeCounter: it starts truth_frames earlier.
                truth_scene = dataclasses.replace(
                    scene, frame_time=(scene.frame_time + shown_at - truth_frames * FRAME_TIME) % 3600.0)
                truth_pipe = Pipeline.from_manifest(manifest, out, ctx, size)
                for _ in range(truth_frames):
                    truth_pipe.render(truth_scene, read="none")
                truth = presented(truth_pipe.render(truth_scene))
                if first:
                    floor = compare(truth, presented(truth_pipe.render(truth_scene)), flip=True)
                    table.add_row(pack.name, "truth, one frame later (the floor)", "", "",
                                  f"{floor.mean:.2f}", f"{floor.flip:.3f}")
                    first = False
                truth_pipe.release()
                c = compare(truth, image, flip=True)
                label = "1/60 s" if ft == FRAME_TIME else f"{ft:.3g} s" + (", then 1/60 s" if finish else "")
                table.add_row("", label, str(frames), f"{wall:.1f}", f"{c.mean:.2f}", f"{c.flip:.3f}")
        console.print(table)
    ctx.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
