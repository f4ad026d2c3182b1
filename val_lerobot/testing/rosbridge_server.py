"""A rosbridge-protocol test server on 127.0.0.1 with a simulated Sawyer behind it.

It speaks the rosbridge v2 JSON protocol over a real websocket (the `websockets` package):
`advertise`, `unadvertise`, `publish`, `subscribe`, `unsubscribe`, `call_service` (answered with
`service_response`; `/rosapi/topics` is implemented, any other service answers result=false) and
`status` for protocol errors, so the product's Sawyer driver runs against it unchanged.

The robot is the project's MuJoCo arm model (`val_lerobot.robots.sawyer.kinematics`) integrated
kinematically: commanded joint velocities (Intera JointCommand, VELOCITY_MODE) move the joints,
clipped to the joint limits; like Intera, it holds position when no command arrived within the
command timeout (set on /robot/limb/right/joint_command_timeout, 0.2 s by default), moves only
while enabled (/robot/set_super_enable), and follows POSITION_MODE commands at a bounded speed.
It publishes /robot/joint_states and /robot/limb/right/endpoint_state at `publish_hz` (~100 Hz),
/robot/state and the gripper's IO state at 10 Hz; the gripper moves to commanded openings at
0.1 m/s.

Fault hooks: `cut_connections()` aborts every client socket (no close handshake, as a pulled
cable), `refuse_connections = True` drops new clients at once, `silence(topic, ...)` stops
publishing topics (all when none given) until `unsilence()`, `set_joint_positions(q)` teleports
the arm (e.g. next to a joint limit), `SimulatedSawyer(endpoint_offset=...)` reports an endpoint
pose that disagrees with the model. `commands` records every JointCommand received with its
arrival time, for tests and the bridge benchmark.

Run standalone for manual trials: `python -m val_lerobot.testing.rosbridge_server --port 9090`.
"""

from __future__ import annotations

import argparse
import asyncio
import collections
import json
import logging
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from val_lerobot.robots.sawyer import intera
from val_lerobot.robots.sawyer.config_sawyer import SAWYER_NEUTRAL
from val_lerobot.robots.sawyer.intera import InteraTopics
from val_lerobot.robots.sawyer.kinematics import SawyerKinematics

logger = logging.getLogger(__name__)

HOST = "127.0.0.1"


@dataclass
class ReceivedCommand:
    t: float
    """time.monotonic() at arrival."""
    mode: int
    names: list[str]
    position: list[float]
    velocity: list[float]


class SimulatedSawyer:
    """Kinematic Sawyer: joint positions integrate the commanded joint velocities (thread-safe)."""

    MAX_JOINT_SPEED = 2.0
    """rad/s: commands beyond this are clipped (Sawyer's slowest joint limit is ~1.7 rad/s)."""
    POSITION_MODE_SPEED = 1.0
    GRIPPER_SPEED = 0.1

    def __init__(self, q0=None, kinematics: SawyerKinematics | None = None, extra_joints=("head_pan",), endpoint_offset=(0.0, 0.0, 0.0)):
        self.kin = kinematics or SawyerKinematics()
        self.endpoint_offset = np.asarray(endpoint_offset, dtype=np.float64)
        """Added to the reported endpoint position: a robot whose frame disagrees with the model."""
        self.names = list(self.kin.joint_names)
        self.extra_joints = list(extra_joints)
        self.q = np.array(SAWYER_NEUTRAL if q0 is None else q0, dtype=np.float64)
        self.qdot = np.zeros(7)
        self.enabled = False
        self.stopped = False
        self.command_timeout = 0.2
        self._mode = 0
        self._cmd = np.zeros(7)
        self._cmd_time = -1e9
        self.gripper_m = intera.GRIPPER_MAX_POSITION_M
        self.gripper_target_m = intera.GRIPPER_MAX_POSITION_M
        self._last = time.monotonic()
        self._lock = threading.Lock()

    def command(self, msg: dict) -> None:
        names = msg.get("names", [])
        mode = int(msg.get("mode", 0))
        values = msg.get("velocity" if mode == intera.VELOCITY_MODE else "position", [])
        index = {n: i for i, n in enumerate(names)}
        with self._lock:
            if mode == intera.VELOCITY_MODE:
                cmd = np.zeros(7)
            elif mode == intera.POSITION_MODE:
                cmd = self.q.copy()
            else:
                return
            for j, name in enumerate(self.names):
                if name in index and index[name] < len(values):
                    cmd[j] = float(values[index[name]])
            self._mode, self._cmd, self._cmd_time = mode, cmd, time.monotonic()

    def set_gripper(self, msg: dict) -> None:
        try:
            args = json.loads(msg.get("args", "{}"))
            value = args["signals"][intera.GRIPPER_POSITION_SIGNAL]["data"][0]
        except (KeyError, IndexError, ValueError, TypeError):
            return
        with self._lock:
            self.gripper_target_m = float(np.clip(value, 0.0, intera.GRIPPER_MAX_POSITION_M))

    def set_joint_positions(self, q) -> None:
        with self._lock:
            self.q = np.array(q, dtype=np.float64)
            self._cmd_time = -1e9

    def step(self, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        with self._lock:
            dt = max(0.0, now - self._last)
            self._last = now
            active = self.enabled and not self.stopped and now - self._cmd_time <= self.command_timeout
            if active and self._mode == intera.VELOCITY_MODE:
                qdot = np.clip(self._cmd, -self.MAX_JOINT_SPEED, self.MAX_JOINT_SPEED)
            elif active and self._mode == intera.POSITION_MODE:
                qdot = np.clip((self._cmd - self.q) / max(dt, 1e-3), -self.POSITION_MODE_SPEED, self.POSITION_MODE_SPEED)
            else:
                qdot = np.zeros(7)
            q = np.clip(self.q + qdot * dt, self.kin.lower, self.kin.upper)
            self.qdot = (q - self.q) / dt if dt > 0 else np.zeros(7)
            self.q = q
            step = self.GRIPPER_SPEED * dt
            self.gripper_m += float(np.clip(self.gripper_target_m - self.gripper_m, -step, step))

    # --- messages ---------------------------------------------------------------------------
    def joint_states_msg(self) -> dict:
        with self._lock:
            q, qd = self.q.copy(), self.qdot.copy()
        n_extra = len(self.extra_joints)
        return {
            "header": intera.header(),
            "name": self.extra_joints + self.names,
            "position": [0.0] * n_extra + q.tolist(),
            "velocity": [0.0] * n_extra + qd.tolist(),
            "effort": [0.0] * (n_extra + 7),
        }

    def endpoint_state_msg(self) -> dict:
        with self._lock:
            q = self.q.copy()
        pos, quat = self.kin.hand_pose(q)
        pos = pos + self.endpoint_offset
        w, x, y, z = quat.tolist()
        zero3 = {"x": 0.0, "y": 0.0, "z": 0.0}
        return {
            "header": intera.header("base"),
            "pose": {"position": dict(zip("xyz", pos.tolist())), "orientation": {"x": x, "y": y, "z": z, "w": w}},
            "twist": {"linear": dict(zero3), "angular": dict(zero3)},
            "wrench": {"force": dict(zero3), "torque": dict(zero3)},
            "valid": True,
        }

    def robot_state_msg(self) -> dict:
        return {
            "homed": True,
            "ready": self.enabled,
            "enabled": self.enabled,
            "stopped": self.stopped,
            "error": False,
            "lowVoltage": False,
            "estop_button": 0,
            "estop_source": 0,
        }

    def gripper_state_msg(self) -> dict:
        with self._lock:
            g = self.gripper_m
        fmt = json.dumps({"type": "float", "role": "input"})
        return {
            "time": intera.ros_time(),
            "device": {"name": "right_gripper", "status": {"tag": "ready", "id": "", "detail": ""}},
            "ports": [],
            "signals": [
                {"name": intera.GRIPPER_POSITION_RESPONSE_SIGNAL, "format": fmt, "data": json.dumps([g]), "status": {}},
                {"name": "is_moving", "format": json.dumps({"type": "bool", "role": "input"}), "data": json.dumps([False]), "status": {}},
            ],
            "commands": [],
            "responses": [],
        }


@dataclass
class _Client:
    conn: object
    subscriptions: dict[str, set] = field(default_factory=dict)
    """topic -> subscribe ids."""
    advertised: dict[str, str] = field(default_factory=dict)
    """topic -> type the client advertised."""


class RosbridgeTestServer:
    """rosbridge v2 websocket server on 127.0.0.1 in a background thread, moving a SimulatedSawyer."""

    def __init__(self, port: int = 0, publish_hz: float = 100.0, robot: SimulatedSawyer | None = None, topics: InteraTopics | None = None):
        self.port = port
        self.publish_hz = publish_hz
        self.robot = robot or SimulatedSawyer()
        self.topics = topics or InteraTopics()
        self.refuse_connections = False
        self.commands: collections.deque[ReceivedCommand] = collections.deque(maxlen=20000)
        self.connections_seen = 0
        self._silenced: set[str] = set()
        self._silence_all = False
        self._clients: list[_Client] = []
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._stop: asyncio.Event | None = None
        self._error: BaseException | None = None
        self._lock = threading.Lock()

    # --- lifecycle ------------------------------------------------------------------------
    @property
    def url(self) -> str:
        return f"ws://{HOST}:{self.port}"

    def start(self) -> "RosbridgeTestServer":
        self._thread = threading.Thread(target=self._thread_main, name="rosbridge-test-server", daemon=True)
        self._thread.start()
        if not self._ready.wait(10.0):
            raise RuntimeError("rosbridge test server did not start within 10 s")
        if self._error is not None:
            raise RuntimeError(f"rosbridge test server failed to start: {self._error}") from self._error
        return self

    def stop(self) -> None:
        if self._loop is not None and self._stop is not None and self._thread is not None and self._thread.is_alive():
            self._loop.call_soon_threadsafe(self._stop.set)
            self._thread.join(timeout=5.0)

    def __enter__(self) -> "RosbridgeTestServer":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def _thread_main(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as exc:  # surfaced by start()
            self._error = exc
            self._ready.set()

    async def _main(self) -> None:
        from websockets.asyncio.server import serve

        self._loop = asyncio.get_running_loop()
        self._stop = asyncio.Event()
        async with serve(self._handle, HOST, self.port, max_size=2**22) as server:
            self.port = server.sockets[0].getsockname()[1]
            self._ready.set()
            publisher = asyncio.create_task(self._publish_loop())
            await self._stop.wait()
            publisher.cancel()
            for client in list(self._clients):
                client.conn.transport.abort()

    # --- fault hooks ----------------------------------------------------------------------
    def cut_connections(self) -> None:
        """Abort every client socket at once (no websocket close handshake)."""

        def _abort():
            for client in list(self._clients):
                client.conn.transport.abort()

        if self._loop is not None:
            self._loop.call_soon_threadsafe(_abort)

    def silence(self, *topics: str) -> None:
        """Stop publishing the given topics (every topic when none are given)."""
        with self._lock:
            if topics:
                self._silenced.update(topics)
            else:
                self._silence_all = True

    def unsilence(self) -> None:
        with self._lock:
            self._silenced.clear()
            self._silence_all = False

    def set_joint_positions(self, q) -> None:
        self.robot.set_joint_positions(q)

    @property
    def n_clients(self) -> int:
        return len(self._clients)

    def velocity_commands(self, since: float = 0.0) -> list[ReceivedCommand]:
        return [c for c in list(self.commands) if c.mode == intera.VELOCITY_MODE and c.t >= since]

    # --- protocol -------------------------------------------------------------------------
    async def _handle(self, conn) -> None:
        self.connections_seen += 1
        if self.refuse_connections:
            conn.transport.abort()
            return
        client = _Client(conn)
        self._clients.append(client)
        try:
            async for raw in conn:
                try:
                    message = json.loads(raw)
                    await self._dispatch(client, message)
                except (ValueError, KeyError, TypeError) as exc:
                    await self._send(client, {"op": "status", "level": "error", "msg": f"bad message: {exc}"})
        except Exception as exc:  # a dropped client ends its handler quietly
            logger.debug("client handler ended: %s", exc)
        finally:
            if client in self._clients:
                self._clients.remove(client)

    async def _send(self, client: _Client, message: dict) -> None:
        try:
            await client.conn.send(json.dumps(message))
        except Exception as exc:  # closed under us
            logger.debug("send failed: %s", exc)

    async def _dispatch(self, client: _Client, message: dict) -> None:
        op = message["op"]
        if op == "advertise":
            client.advertised[message["topic"]] = message.get("type", "")
        elif op == "unadvertise":
            client.advertised.pop(message["topic"], None)
        elif op == "subscribe":
            client.subscriptions.setdefault(message["topic"], set()).add(message.get("id"))
        elif op == "unsubscribe":
            ids = client.subscriptions.get(message["topic"], set())
            ids.discard(message.get("id"))
            if not ids or message.get("id") is None:
                client.subscriptions.pop(message["topic"], None)
        elif op == "publish":
            await self._on_publish(client, message["topic"], message.get("msg", {}))
        elif op == "call_service":
            await self._on_service(client, message)
        else:
            await self._send(client, {"op": "status", "level": "error", "id": message.get("id"), "msg": f"unknown op {op!r}"})

    async def _on_publish(self, client: _Client, topic: str, msg: dict) -> None:
        t = self.topics
        if topic == t.joint_command:
            self.commands.append(
                ReceivedCommand(time.monotonic(), int(msg.get("mode", 0)), list(msg.get("names", [])), list(msg.get("position", [])), list(msg.get("velocity", [])))
            )
            self.robot.command(msg)
        elif topic == t.enable:
            self.robot.enabled = bool(msg.get("data"))
        elif topic == t.joint_command_timeout:
            self.robot.command_timeout = float(msg.get("data", 0.2))
        elif topic == t.gripper_command:
            self.robot.set_gripper(msg)
        for other in list(self._clients):  # ordinary pub/sub to other subscribers of the topic
            if other is not client and topic in other.subscriptions:
                await self._send(other, {"op": "publish", "topic": topic, "msg": msg})

    async def _on_service(self, client: _Client, message: dict) -> None:
        service = message.get("service", "")
        response = {"op": "service_response", "service": service, "id": message.get("id")}
        if service == "/rosapi/topics":
            t = self.topics
            names = [t.joint_states, t.endpoint_state, t.robot_state, t.gripper_state, t.joint_command, t.enable]
            types = [intera.TYPE_JOINT_STATE, intera.TYPE_ENDPOINT_STATE, intera.TYPE_ASSEMBLY_STATE, intera.TYPE_IO_STATUS, intera.TYPE_JOINT_COMMAND, intera.TYPE_BOOL]
            response.update(values={"topics": names, "types": types}, result=True)
        else:
            response.update(values=f"service {service} does not exist", result=False)
        await self._send(client, response)

    def _is_silent(self, topic: str) -> bool:
        with self._lock:
            return self._silence_all or topic in self._silenced

    async def _broadcast(self, topic: str, msg_fn) -> None:
        if self._is_silent(topic):
            return
        targets = [c for c in self._clients if topic in c.subscriptions]
        if not targets:
            return
        text = json.dumps({"op": "publish", "topic": topic, "msg": msg_fn()})
        for client in targets:
            try:
                await client.conn.send(text)
            except Exception as exc:
                logger.debug("send to a closing client failed: %s", exc)

    async def _publish_loop(self) -> None:
        period = 1.0 / self.publish_hz
        slow_every = max(1, int(round(self.publish_hz / 10.0)))
        tick = 0
        next_t = time.monotonic()
        t = self.topics
        while True:
            self.robot.step()
            await self._broadcast(t.joint_states, self.robot.joint_states_msg)
            await self._broadcast(t.endpoint_state, self.robot.endpoint_state_msg)
            if tick % slow_every == 0:
                await self._broadcast(t.robot_state, self.robot.robot_state_msg)
                await self._broadcast(t.gripper_state, self.robot.gripper_state_msg)
            tick += 1
            next_t += period
            delay = next_t - time.monotonic()
            if delay < -0.5:  # fell far behind (a stalled machine): resynchronise
                next_t = time.monotonic()
                delay = 0.0
            await asyncio.sleep(max(0.0, delay))


def main() -> None:
    parser = argparse.ArgumentParser(description="rosbridge-protocol test server with a simulated Sawyer (127.0.0.1)")
    parser.add_argument("--port", type=int, default=9090)
    parser.add_argument("--publish-hz", type=float, default=100.0)
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO)
    server = RosbridgeTestServer(port=args.port, publish_hz=args.publish_hz).start()
    print(f"rosbridge test server on {server.url} (Ctrl-C to stop)", flush=True)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        server.stop()


if __name__ == "__main__":
    main()
