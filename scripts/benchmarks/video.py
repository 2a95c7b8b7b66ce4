"""Rendering a run to a video against the encoder alone."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .common import bench, timed


@bench
def video(args) -> dict:
    """Wall time of render_video.py's work on a run of --steps control steps at its default speed (10 simulated
    s per video second, 20 frames per s), beside the time the batch runner took for the run and the floor: the
    same number of frames of the empty arena through the same H.264 encoder, nothing drawn."""
    import tempfile

    import imageio_ffmpeg

    from hk_bringup.batch import Run
    from hk_bringup.params import load_experiment
    from hk_bringup.results import summarize, write_run_dir
    from hk_bringup.video import make_video
    from hk_view.video import Frames
    cfg = load_experiment(None)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        run = Run(cfg)
        trace = np.array([run.step() for _ in range(args.steps)])
        run.close()
        run_s = time.perf_counter() - t0
        write_run_dir(tmp, cfg, trace, summarize(cfg, trace, run_s, False, "batch"), None)
        frames = make_video(tmp, tmp / "warm.mp4", start=0.0, end=5.0)      # imports and the encoder started
        render_s = timed(lambda: make_video(tmp, tmp / "run.mp4"), args.repeats)
        frames = make_video(tmp, tmp / "run.mp4")
        empty = np.ascontiguousarray(np.asarray(Frames(cfg.sim, cfg.task, 720).background))

        def encode_only():
            writer = imageio_ffmpeg.write_frames(str(tmp / "floor.mp4"), (empty.shape[1], empty.shape[0]), fps=20,
                                                 quality=7, macro_block_size=16)
            writer.send(None)
            for _ in range(frames):
                writer.send(empty)
            writer.close()
        floor_s = timed(encode_only, args.repeats)
    return {"steps": args.steps, "frames": frames, "run_batch_s": run_s, "render_s": render_s,
            "floor_encode_only_s": floor_s, "render_vs_run": render_s / run_s,
            "render_vs_floor": render_s / floor_s,
            "target": "drawing costs at most what encoding does (render within 2x the encoder floor)"}
