"""Episodes to a rerun recording: camera frames, actions, state, on a frame timeline."""

from __future__ import annotations

from pathlib import Path

from val_lerobot.viz.episode import EpisodeView


def log_episodes(episodes: list[EpisodeView], app_id: str, rrd_path: Path | None = None, spawn: bool = False):
    """Log episodes to a new rerun recording; saved to `rrd_path` and/or shown in a spawned viewer."""
    import rerun as rr

    rec = rr.RecordingStream(application_id=app_id)
    if spawn:
        rec.spawn()
    if rrd_path is not None:
        rrd_path = Path(rrd_path)
        rrd_path.parent.mkdir(parents=True, exist_ok=True)
        rec.save(rrd_path)
    for ep in episodes:
        base = f"episode_{ep.index}"
        rec.log(f"{base}/task", rr.TextDocument(f"{ep.task} (scene {ep.scene_seed})"), static=True)
        for t in range(ep.length):
            rec.set_time("frame_index", sequence=t)
            rec.set_time("timestamp", duration=t / ep.fps)
            for cam, frames in ep.images.items():
                rec.log(f"{base}/{cam}", rr.Image(frames[t]))
            for key, values in ep.vectors.items():
                names = ep.names.get(key) or [str(i) for i in range(values.shape[1])]
                for name, v in zip(names, values[t]):
                    rec.log(f"{base}/{key}/{name}", rr.Scalars(float(v)))
    rec.flush()
    if rrd_path is not None:
        rec.disconnect()
    return rrd_path
