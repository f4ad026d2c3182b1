"""val-record: episodes from any LeRobot Robot driven by any Teleoperator into a LeRobotDataset v3.0."""

from val_lerobot.record.config import RecordConfig
from val_lerobot.robots.scheduler import RateScheduler, TimingStats
from val_lerobot.record.session import EXIT_INTERRUPTED, RecordSummary, record

__all__ = ["EXIT_INTERRUPTED", "RateScheduler", "RecordConfig", "RecordSummary", "TimingStats", "record"]
