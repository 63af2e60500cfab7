"""An rclpy robot stand-in: a separate process speaking hriplan's ROS 2 interface.

    python ros2_robot.py --answers answers.json --lose-at-listen 3 --log log.jsonl

It serves ``<ns>/robot/ready``, beats ``<ns>/heartbeat``, answers every
command topic with the scripted patient's percepts on ``<ns>/result`` /
``<ns>/event`` / ``<ns>/person_present``, and sends one malformed and one
unknown message at the start (the back end must log and ignore them). It logs,
per command, the monotonic time it arrived and when the previous terminal
percept was published, so the test can measure percept → next command latency
across the two processes.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")

import rclpy
from patient import ScriptedPatient
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Bool, Empty, String
from std_srvs.srv import Trigger

from hriplan.robots.ros2.backend import reliable_qos
from hriplan.robots.ros2.interface import COMMAND_KINDS, RESULT_TYPES, Topics


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--namespace", default="/hriplan")
    parser.add_argument("--answers", type=Path)
    parser.add_argument("--lose-at-listen", type=int)
    parser.add_argument("--log", type=Path)
    parser.add_argument("--crash-after", type=int, help="die (no cleanup) at this command")
    options = parser.parse_args()
    answers = json.loads(options.answers.read_text()) if options.answers else {}
    patient = ScriptedPatient(
        answers=answers, lose_at_listen=options.lose_at_listen, log_path=options.log
    )
    topics = Topics(options.namespace)
    rclpy.init()
    node = rclpy.create_node("hriplan_robot_standin")
    qos = reliable_qos()
    result = node.create_publisher(String, topics.result, qos)
    event = node.create_publisher(String, topics.event, qos)
    person = node.create_publisher(Bool, topics.person_present, qos)
    heartbeat = node.create_publisher(Empty, topics.heartbeat, qos)
    state: dict[str, Any] = {"last_terminal_ns": None, "noise_sent": False}

    def publish_json(publisher: Any, data: dict[str, Any] | str) -> None:
        message = String()
        message.data = data if isinstance(data, str) else json.dumps(data)
        publisher.publish(message)

    def on_command(message: Any) -> None:
        arrived = time.monotonic_ns()
        command = json.loads(message.data)
        state["commands"] = state.get("commands", 0) + 1
        if options.crash_after is not None and state["commands"] >= options.crash_after:
            os._exit(3)  # like a robot that loses power: no goodbye to the DDS peers
        patient.log(
            {
                "command": command.get("type"),
                "id": command.get("id"),
                "arrived_ns": arrived,
                "after_terminal_ns": state["last_terminal_ns"],
            }
        )
        if not state["noise_sent"]:
            state["noise_sent"] = True
            publish_json(event, "{not json")
            publish_json(event, {"type": "laser_scan_overflow", "detail": 1})
        for percept in patient.on_command(command):
            kind = percept["type"]
            if kind in {"person_lost", "person_detected"}:
                flag = Bool()
                flag.data = kind == "person_detected"
                person.publish(flag)
            elif kind in RESULT_TYPES:
                publish_json(result, percept)
                state["last_terminal_ns"] = time.monotonic_ns()
            else:
                publish_json(event, percept)

    for kind in COMMAND_KINDS:
        node.create_subscription(String, topics.command(kind), on_command, qos)

    def on_ready(_request: Any, response: Any) -> Any:
        response.success = True
        response.message = "ros2-standin"
        return response

    node.create_service(Trigger, topics.ready, on_ready)
    node.create_timer(0.1, lambda: heartbeat.publish(Empty()))
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    running = {"on": True}
    signal.signal(signal.SIGTERM, lambda *_: running.update(on=False))
    print("ready", flush=True)
    while running["on"] and rclpy.ok():
        executor.spin_once(timeout_sec=0.05)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
