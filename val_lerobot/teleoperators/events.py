"""Episode-control events a person (or a script) raises while recording: end early, re-record, stop."""

from __future__ import annotations

import enum


class EpisodeEvent(enum.Enum):
    """What the operator asked the recording loop to do, besides moving the robot."""

    END_EPISODE = "end_episode"
    """Stop the current episode now and keep it."""
    RERECORD = "rerecord"
    """Stop the current episode now, discard it, and record it again."""
    STOP = "stop"
    """Stop the current episode (keep it) and end the recording session."""
