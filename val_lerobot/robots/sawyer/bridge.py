"""The rosbridge link to the robot: latest robot state in, Intera commands out (roslibpy).

`InteraBridge` holds one websocket connection (rosbridge v2 JSON protocol) to the robot's ROS 1
machine. Subscription callbacks run on roslibpy's event-loop thread and only store the newest
message with its arrival time; readers take a consistent copy under a lock. A dropped connection
is latched (`lost_reason`) and never silently re-established: roslibpy's automatic reconnection is
switched off, so a robot that lost its driver stays stopped until a person reconnects.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass

import numpy as np

from val_lerobot.errors import UserError
from val_lerobot.robots.sawyer import intera
from val_lerobot.robots.sawyer.intera import InteraTopics

logger = logging.getLogger(__name__)


@dataclass
class Stamped:
    value: object
    received: float
    """time.monotonic() at arrival."""


def _stop_reconnecting(ros) -> None:
    """Switch off roslibpy's automatic reconnection (Twisted or asyncio transport)."""
    factory = ros.factory
    if hasattr(factory, "stopTrying"):  # twisted ReconnectingClientFactory
        factory.stopTrying()
    if hasattr(factory, "_stop"):  # asyncio transport's reconnect flag
        factory._stop = True


class InteraBridge:
    """State cache and publishers for one Sawyer behind rosbridge at ws://host:port."""

    def __init__(self, host: str, port: int, topics: InteraTopics, *, transport: str | None = None, use_gripper: bool = True):
        self.host = host
        self.port = port
        self.topics = topics
        self.transport = transport
        self.use_gripper = use_gripper
        self.url = f"ws://{host}:{port}"
        self._lock = threading.Lock()
        self._latest: dict[str, Stamped] = {}
        self._ros = None
        self._publishers: dict[str, object] = {}
        self._subscribers: list[object] = []
        self._closing = False
        self.lost_reason: str | None = None
        """Why the connection dropped (None while it is up or was closed by us)."""
        self.lost_event = threading.Event()

    # --- connection ---------------------------------------------------------------------
    def connect(self, timeout: float) -> None:
        """Open the websocket; a clear UserError when nothing answers at host:port in time."""
        import roslibpy

        kwargs = {"transport": self.transport} if self.transport else {}
        try:
            self._ros = roslibpy.Ros(host=self.host, port=self.port, **kwargs)
            self._ros.on("close", self._on_close)  # before run(): a socket closed right after opening counts
            self._ros.run(timeout=timeout)
        except Exception as exc:  # RosTimeoutError, or a transport error
            if self._ros is not None:
                _stop_reconnecting(self._ros)
            self._ros = None
            if self.lost_reason is not None:  # something answered, then dropped the socket before it was ready
                raise UserError(f"{self.lost_reason} while connecting: rosbridge accepted the websocket and dropped it; "
                                "check its log on the robot's ROS machine") from exc
            raise UserError(
                f"rosbridge unreachable at {self.url}: no websocket connection within {timeout:g} s ({exc}). "
                "Start it on the robot's ROS machine (`roslaunch rosbridge_server rosbridge_websocket.launch`) "
                "and check robot.host / robot.port."
            ) from exc
        # From here on a drop is a fault, not something to retry behind the user's back.
        _stop_reconnecting(self._ros)
        self._subscribe(self.topics.joint_states, intera.TYPE_JOINT_STATE, "joint_states")
        self._subscribe(self.topics.endpoint_state, intera.TYPE_ENDPOINT_STATE, "endpoint_state")
        self._subscribe(self.topics.robot_state, intera.TYPE_ASSEMBLY_STATE, "robot_state")
        if self.use_gripper:
            self._subscribe(self.topics.gripper_state, intera.TYPE_IO_STATUS, "gripper_state")
        self._advertise(self.topics.joint_command, intera.TYPE_JOINT_COMMAND)
        self._advertise(self.topics.joint_command_timeout, intera.TYPE_FLOAT64)
        self._advertise(self.topics.enable, intera.TYPE_BOOL)
        if self.use_gripper:
            self._advertise(self.topics.gripper_command, intera.TYPE_IO_COMMAND)

    @property
    def is_connected(self) -> bool:
        return self._ros is not None and bool(self._ros.is_connected) and self.lost_reason is None

    def _on_close(self, *args) -> None:
        if self._closing:
            return
        self.lost_reason = f"the websocket to rosbridge at {self.url} closed"
        self.lost_event.set()
        logger.error("%s", self.lost_reason)

    def close(self) -> None:
        """Unsubscribe and close the websocket (idempotent)."""
        self._closing = True
        ros, self._ros = self._ros, None
        if ros is None:
            return
        _stop_reconnecting(ros)
        try:
            if ros.is_connected and self.lost_reason is None:
                ros.close(timeout=2.0)
        except Exception as exc:  # closing a half-dead socket must not mask the original error
            logger.warning("closing the rosbridge connection to %s: %s", self.url, exc)

    # --- subscriptions --------------------------------------------------------------------
    def _subscribe(self, name: str, msg_type: str, key: str) -> None:
        import roslibpy

        topic = roslibpy.Topic(self._ros, name, msg_type, queue_length=1, reconnect_on_close=False)

        def store(msg, key=key):
            now = time.monotonic()
            with self._lock:
                self._latest[key] = Stamped(msg, now)

        topic.subscribe(store)
        self._subscribers.append(topic)

    def _advertise(self, name: str, msg_type: str) -> None:
        import roslibpy

        topic = roslibpy.Topic(self._ros, name, msg_type, queue_size=1, reconnect_on_close=False)
        topic.advertise()
        self._publishers[name] = topic

    def latest(self, key: str) -> Stamped | None:
        with self._lock:
            return self._latest.get(key)

    def wait_for_state(self, timeout: float) -> None:
        """Wait until every subscribed topic has delivered a message; else name the silent ones."""
        keys = {
            "joint_states": (self.topics.joint_states, intera.TYPE_JOINT_STATE),
            "endpoint_state": (self.topics.endpoint_state, intera.TYPE_ENDPOINT_STATE),
            "robot_state": (self.topics.robot_state, intera.TYPE_ASSEMBLY_STATE),
        }
        if self.use_gripper:
            keys["gripper_state"] = (self.topics.gripper_state, intera.TYPE_IO_STATUS)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if all(self.latest(k) is not None for k in keys) or self.lost_reason:
                break
            time.sleep(0.01)
        if self.lost_reason:
            raise UserError(f"{self.lost_reason} while waiting for the robot's topics")
        missing = [f"{name} ({msg_type})" for k, (name, msg_type) in keys.items() if self.latest(k) is None]
        if missing:
            hint = " Is the gripper attached? Set robot.use_gripper=false for an arm without one." if any(
                "gripper" in m for m in missing
            ) else ""
            raise UserError(
                f"no messages within {timeout:g} s on {', '.join(missing)} from rosbridge at {self.url}. "
                f"Check on the robot that the topic is published (`rostopic hz <topic>`) and that the Intera "
                f"software is running, or set robot.topics.* to the robot's names.{hint}"
            )

    def joint_state(self, names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray, float] | None:
        """(q, qdot, arrival time) of the named joints from the newest JointState, or None."""
        stamped = self.latest("joint_states")
        if stamped is None:
            return None
        parsed = intera.joint_state_by_name(stamped.value, names)
        if parsed is None:
            return None
        q, qd = parsed
        return np.array(q), np.array(qd), stamped.received

    # --- publishing -----------------------------------------------------------------------
    def publish(self, topic: str, msg: dict) -> bool:
        """Publish when connected; False (nothing queued) when the link is down."""
        import roslibpy

        if not self.is_connected:
            return False
        self._publishers[topic].publish(roslibpy.Message(msg))
        return True

    def publish_joint_command(self, msg: dict) -> bool:
        return self.publish(self.topics.joint_command, msg)

    def publish_enable(self, enabled: bool) -> bool:
        return self.publish(self.topics.enable, {"data": bool(enabled)})

    def publish_command_timeout(self, seconds: float) -> bool:
        return self.publish(self.topics.joint_command_timeout, {"data": float(seconds)})

    def publish_gripper(self, position_m: float) -> bool:
        if not self.use_gripper:
            return False
        return self.publish(self.topics.gripper_command, intera.gripper_position_command(position_m))
