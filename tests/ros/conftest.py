"""Fixtures of the rclpy tests: one ROS_DOMAIN_ID per test run, loopback
only, the built node started as a subprocess in a namespace of its own per
test, and bounded waits that spin an rclpy node until a condition holds."""

import os
import pathlib
import re
import subprocess
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The ROS prefix the tests run against: install/ (Kilted) unless an env.sh
# of another distro's prefix is sourced (scripts/setup.sh --distro jazzy
# writes install-jazzy/env.sh), and the venv of its wheels.
PREFIX = pathlib.Path(os.environ.get("DRILLSTRING_PREFIX", ROOT / "install"))
VENV = pathlib.Path(os.environ.get("VIRTUAL_ENV", ROOT / ".venv"))
DISTRO = os.environ.get("DRILLSTRING_DISTRO", "kilted")
NODE = PREFIX / "lib" / "drillstring_sim" / "drillstring_node"

# Set before rclpy initialises: a domain of this run's own (Fast DDS accepts
# 0..232; the process id spreads parallel runs), discovery on loopback only.
os.environ["ROS_DOMAIN_ID"] = os.environ.get("DRILLSTRING_TEST_DOMAIN", str(1 + os.getpid() % 200))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

import rclpy  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy  # noqa: E402

QOS = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


class Ros:
    """A test-side rclpy node with helpers."""

    def __init__(self, name):
        self.node = rclpy.create_node(name)
        self.executor = rclpy.executors.SingleThreadedExecutor()
        self.executor.add_node(self.node)

    def spin_until(self, condition, timeout, what):
        """Spins until condition() is true; fails the test after timeout s."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return
            self.executor.spin_once(timeout_sec=0.05)
        if condition():
            return
        pytest.fail(f"timed out after {timeout} s waiting for {what}")

    def spin_for(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    def collect(self, msg_type, topic, qos=QOS, matched=False):
        """Subscribes and returns the list the messages are appended to;
        with matched=True, first waits until a publisher is matched.
        That is rclpy's side only: the node may match this reader a moment
        later, and what it writes before then is not sent here. A test that
        needs the very first samples runs a little, waits for a sample,
        resets and measures from there (test_rig.since_reset)."""
        got = []
        sub = self.node.create_subscription(msg_type, topic, got.append, qos)
        if matched:
            self.spin_until(lambda: sub.get_publisher_count() > 0, 20.0, f"a publisher matched on {topic}")
        return got

    def call(self, srv_type, name, request, timeout=20.0):
        client = self.node.create_client(srv_type, name)
        self.spin_until(client.service_is_ready, timeout, f"service {name}")
        future = client.call_async(request)
        self.spin_until(future.done, timeout, f"answer of {name}")
        return future.result()

    def destroy(self):
        self.executor.remove_node(self.node)
        self.node.destroy_node()


class NodeProcess:
    """The drillstring node as a subprocess."""

    def __init__(self, namespace, params, overrides=(), extra=(), preexec_fn=None):
        self.namespace = namespace
        args = [str(NODE), *extra, "--ros-args", "--params-file", str(ROOT / params), "-r", f"__ns:={namespace}"]
        for o in overrides:
            args += ["-p", o]
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     preexec_fn=preexec_fn)

    def topic(self, name):
        return f"{self.namespace}/{name}"

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(2)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=5)
        return self.proc.returncode


@pytest.fixture(scope="session")
def ros_context():
    assert NODE.exists(), f"{NODE} missing: run scripts/setup.sh"
    rclpy.init()
    yield
    rclpy.shutdown()


@pytest.fixture
def ros(ros_context, request):
    r = Ros("test_" + re.sub(r"[^A-Za-z0-9]+", "_", request.node.name)[:40].strip("_"))
    yield r
    r.destroy()


@pytest.fixture
def start_node(request):
    started = []
    counter = [0]

    def start(params="params/default.yaml", overrides=(), extra=(), namespace=None, preexec_fn=None):
        counter[0] += 1
        # A valid ROS namespace: letters, digits, single underscores.
        base = re.sub(r"[^A-Za-z0-9]+", "_", request.node.name)[:30].strip("_")
        ns = namespace or f"/t_{base}_{counter[0]}"
        n = NodeProcess(ns, params, overrides, extra, preexec_fn)
        started.append(n)
        return n

    yield start
    for n in started:
        n.stop()
