"""Faults a hostile or careless peer can cause, and what the node promises:
undecodable samples are counted and warned about and do not affect later
ones; warnings are throttled; tiny or huge real-time factors and huge step
requests neither panic nor block services and signals; malformed names and
non-regular params files are refused before any DDS traffic."""

import math
import os
import signal
import subprocess
import sys
import threading
import time

import pytest
from rosbags.highlevel import AnyReader

from diagnostic_msgs.msg import DiagnosticArray
from drillstring_sim.msg import SurfaceTorque, BitState
from drillstring_sim.srv import StepSimulation
from rcl_interfaces.msg import Log
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_srvs.srv import SetBool

from conftest import NODE, ROOT, QOS
from test_node import diag_value, publisher, t


def set_rtf(ros, n, value):
    req = SetParameters.Request(parameters=[Parameter("node.real_time_factor", value=value).to_parameter_msg()])
    return ros.call(SetParameters, f"{n.namespace}/drillstring_sim/set_parameters", req).results[0]


def test_an_empty_sample_does_not_silence_its_publisher(ros, start_node):
    n = start_node("params/thesis_spin_up.yaml", ["node.start_paused:=true"])
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    logs = ros.collect(Log, "/rosout")
    torque = publisher(ros, SurfaceTorque, n.topic("surface_torque"))
    # A zero-length sample, then garbage and a truncated payload (CDR
    # header and 3 of the torque's 8 bytes), all from the same publisher.
    torque.publish(b"")
    torque.publish(b"\x00\x01\x00\x00\x01\x02\x03")
    torque.publish(b"\xff\xfe\xfd")
    ros.spin_until(lambda: diag_value(diags, "undecodable_inputs") == "3", 20.0, "3 undecodable samples counted")
    assert diag_value(diags, "rejected_surface_torque") == "3"
    # The next good command from the same publisher is taken.
    torque.publish(SurfaceTorque(torque=2500.0))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "1", 20.0, "the good command after them")
    ros.spin_until(lambda: any(m.level == 30 and "does not decode" in m.msg for m in logs), 20.0, "a warning")


def test_rejection_warnings_are_throttled_and_all_counted(ros, start_node):
    n = start_node(overrides=["node.start_paused:=true"])
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    logs = ros.collect(Log, "/rosout")
    torque = publisher(ros, SurfaceTorque, n.topic("surface_torque"))
    t0 = time.monotonic()
    for _ in range(3000):
        torque.publish(SurfaceTorque(torque=float("nan")))
    # The node's reader keeps the last 10 samples: a burst this fast loses
    # some there; what arrives is refused and counted. Wait until the count
    # stops growing.
    def settled(last=[None, 0.0]):
        v = diag_value(diags, "rejected_surface_torque")
        if v != last[0]:
            last[0], last[1] = v, time.monotonic()
        return v is not None and int(v) >= 100 and time.monotonic() - last[1] > 2.5
    ros.spin_until(settled, 60.0, "the rejections counted")
    counted = int(diag_value(diags, "rejected_surface_torque"))
    elapsed = time.monotonic() - t0
    warnings = [m for m in logs if m.level == 30 and "surface_torque" in m.msg]
    # A burst of 10, then at most one per second.
    assert 10 <= len(warnings) <= 10 + elapsed + 1, (len(warnings), elapsed, counted)
    assert len(warnings) < counted
    if counted > 11:
        # The next warning after a quiet second reports how many were held.
        torque.publish(SurfaceTorque(torque=float("nan")))
        ros.spin_until(lambda: any("more on surface_torque" in m.msg for m in logs), 5.0,
                       "a warning with the count of those held back")


@pytest.mark.parametrize("value", ["1e-300", "1e-9", "2e6", "inf"])
def test_a_real_time_factor_out_of_range_is_refused_at_start(value):
    cmd = [str(NODE), "--ros-args", "--params-file", str(ROOT / "params/default.yaml"),
           "-p", f"node.real_time_factor:={value}"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "node.real_time_factor" in p.stderr, p.stderr
    assert "inf]" not in p.stderr, p.stderr


def test_rate_changes_act_at_once_and_tiny_rates_never_freeze_the_node(ros, start_node):
    n = start_node()
    clocks = ros.collect(Clock, "/clock")
    ros.spin_until(lambda: len(clocks) > 5, 20.0, "/clock")
    for bad in [1e-300, 2e6, float("inf"), float("nan")]:
        r = set_rtf(ros, n, bad)
        assert not r.successful and "node.real_time_factor" in r.reason, (bad, r.reason)
    assert set_rtf(ros, n, 1e-6).successful
    ros.spin_for(0.5)
    frozen = t(clocks[-1].clock)
    # Services still answer, and a new rate acts at once: at 1.0 the sim
    # gains its first half second within a second of the answer.
    assert set_rtf(ros, n, 1.0).successful
    ros.spin_until(lambda: t(clocks[-1].clock) > frozen + 0.5, 1.5, "the sim running again")
    assert n.proc.poll() is None


def test_a_huge_step_request_is_refused_and_a_long_one_is_interruptible(ros, start_node):
    n = start_node(overrides=["node.start_paused:=true"])
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=4_000_000_000))
    assert not r.success and "at most" in r.message, r.message
    clocks = ros.collect(Clock, "/clock", matched=True)
    client = ros.node.create_client(StepSimulation, n.topic("step"))
    ros.spin_until(client.service_is_ready, 20.0, "step")
    long_step = client.call_async(StepSimulation.Request(steps=9_000_000))
    # The node is paused at t = 0, so sim time moving proves the step is
    # running (a fixed sleep raced a loaded machine: the request could land
    # after the resume below).
    ros.spin_until(lambda: any(t(c.clock) > 0.0 for c in clocks), 20.0, "sim time moving under the step request")
    # While it runs, other services answer, and resuming interrupts it.
    t0 = time.monotonic()
    r = ros.call(SetBool, n.topic("pause"), SetBool.Request(data=False))
    assert r.success and time.monotonic() - t0 < 2.0
    ros.spin_until(long_step.done, 5.0, "the interrupted step request's answer")
    assert not long_step.result().success and "interrupted" in long_step.result().message


@pytest.mark.parametrize("overrides", [["node.real_time_factor:=1e-6"], ["node.start_paused:=true"]])
def test_sigint_and_sigterm_stop_the_node_promptly(ros, start_node, overrides):
    for sig in (signal.SIGINT, signal.SIGTERM):
        n = start_node(overrides=overrides)
        ros.call(GetParameters, f"{n.namespace}/drillstring_sim/get_parameters",
                 GetParameters.Request(names=["string.segments"]))
        if "start_paused" in overrides[0]:
            clocks = ros.collect(Clock, "/clock", matched=True)
            client = ros.node.create_client(StepSimulation, n.topic("step"))
            ros.spin_until(client.service_is_ready, 20.0, "step")
            client.call_async(StepSimulation.Request(steps=9_000_000))
            # The signal must land while the long step is running.
            ros.spin_until(lambda: any(t(c.clock) > 0.0 for c in clocks), 20.0, "sim time moving under the step")
        t0 = time.monotonic()
        n.proc.send_signal(sig)
        n.proc.wait(timeout=10)
        assert time.monotonic() - t0 < 5.0
        assert n.proc.returncode == 0, n.proc.stderr.read()


@pytest.mark.parametrize("ns,needle", [("/a//b", "empty name token"), ("/a/9b", "starts with a digit"),
                                        ("/a-b", "letters, digits")])
def test_a_malformed_namespace_is_refused_before_dds(ns, needle):
    p = subprocess.run([str(NODE), "--ros-args", "-r", f"__ns:={ns}"], capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and needle in p.stderr, (p.returncode, p.stderr)


def test_a_fifo_params_file_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "params.yaml"
    os.mkfifo(fifo)
    for cmd in ([str(NODE), "--ros-args", "--params-file", str(fifo)],
                [str(ROOT / "target/release/drillstring_sim"), "simulate", "--params", str(fifo), "--duration", "0.01",
                 "--output", str(tmp_path / "o.csv")]):
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
        assert p.returncode != 0 and "not a regular file" in p.stderr, (cmd, p.stderr)


def test_more_stabilizers_than_bodies_are_refused():
    depths = "[" + ", ".join(str(0.1 * (i + 1)) for i in range(40)) + "]"
    p = subprocess.run([str(NODE), "--ros-args", "--params-file", str(ROOT / "params/default.yaml"),
                        "-p", f"stabilizers.depths:={depths}"], capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and "stabilizers.depths" in p.stderr and "at most 30" in p.stderr, p.stderr


def in_graph(ros, ns):
    """What an rclpy peer's graph still holds of the node in ns: its name,
    its surface_torque subscription, its pause service."""
    node = ros.node
    return {
        "node name": ("drillstring_sim", ns) in node.get_node_names_and_namespaces(),
        "subscription": node.count_subscribers(f"{ns}/surface_torque") > 0,
        "service": any(name == f"{ns}/pause" for name, _ in node.get_service_names_and_types()),
    }


def test_a_stopped_node_leaves_the_ros_graph_at_once(ros, start_node):
    """On a clean stop the node disposes its DDS participant; peers drop it
    and all its endpoints at once. Without a key hash in that dispose (a
    RustDDS bug, vendor/README.md) Fast DDS ignored it and kept the stopped
    node in `ros2 node list`, `topic list` and `service list` until its
    lease ran out (50 s). 5 s is far above the loopback delivery of the
    dispose and far below the lease."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        n = start_node()
        ros.spin_until(lambda: all(in_graph(ros, n.namespace).values()), 20.0, "the node in the graph")
        n.proc.send_signal(sig)
        assert n.proc.wait(timeout=10) == 0, n.proc.stderr.read()
        ros.spin_until(lambda: not any(in_graph(ros, n.namespace).values()), 5.0,
                       f"the node stopped by {sig.name} to leave the graph")


def test_a_second_node_of_the_same_name_refuses_to_start_and_the_first_runs_on(ros, start_node, tmp_path):
    """Two nodes of one full name would both publish /clock (interleaved, so
    going backwards) and answer the same services. The newcomer finds the
    running one in the ROS graph, exits non-zero naming it; the first is
    unaffected."""
    first = start_node(overrides=["node.publish_rate:=100.0"])
    bits = ros.collect(BitState, first.topic("bit_state"), matched=True)
    # Past its start window (1 s, src/node/dds.rs): at real-time factor 1,
    # sim time past 1.5 s is more than 1.5 s since the start.
    ros.spin_until(lambda: bits and t(bits[-1].header.stamp) > 1.5, 20.0, "the first node 1.5 s on")
    # The first node is in the graph (its ros_discovery_info is out).
    ns = first.namespace
    ros.spin_until(lambda: ("drillstring_sim", ns) in ros.node.get_node_names_and_namespaces(),
                   20.0, "the first node in the ROS graph")
    clocks = ros.collect(Clock, "/clock", matched=True)
    # The newcomer records what it publishes: its bag shows what it put out
    # before it refused (every output and /clock go through the recorder).
    bag = tmp_path / "second_bag"
    second = start_node(namespace=ns, overrides=["node.record:=true", f"node.record_path:={bag}"])
    t0 = time.monotonic()
    try:
        rc = second.proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail("the second node of the same name kept running")
    took = time.monotonic() - t0
    err = second.proc.stderr.read()
    print(f"the second node exited with {rc} after {took:.2f} s")
    assert rc != 0, err
    assert "already running" in err and f"{ns}/drillstring_sim" in err, err
    # The refused node disposed its participant: peers dropped its endpoints,
    # so none of the first node's services is left unmatched (a reply
    # writer of the refused node announced and its request reader not, say).
    # It once lingered for the 50 s lease and a new client waited for it.
    # The first runs on: still publishing, still answering.
    assert first.proc.poll() is None
    n0 = len(bits)
    ros.spin_until(lambda: len(bits) > n0 + 20, 20.0, "the first node still publishing")
    r = ros.call(SetBool, first.topic("pause"), SetBool.Request(data=True))
    assert r.success, r.message
    # The newcomer refused within its start window, before its simulation
    # started: it published no /clock and no output (it once ran ~0.2 s,
    # a /clock from 0 beside the first node's, which goes backwards at any
    # subscriber that got it), only its own /diagnostics status, and /clock
    # here never went backwards.
    with AnyReader([bag]) as reader:
        published = [(conn.topic, stamp) for conn, stamp, _ in reader.messages() if conn.topic != "/diagnostics"]
    assert not published, published[:5]
    stamps = [t(c.clock) for c in clocks]
    assert len(stamps) > 20, len(stamps)
    backwards = [(a, b) for a, b in zip(stamps, stamps[1:]) if b < a]
    assert not backwards, backwards[:5]


def secured_env(**settings):
    env = dict(os.environ)
    env.update(settings)
    return env


def test_under_enforce_a_node_that_cannot_secure_itself_refuses_to_start_as_rcl_does(tmp_path):
    cmd = [str(NODE), "--ros-args", "--params-file", str(ROOT / "params/default.yaml")]
    enforce = dict(ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Enforce")
    # No keystore: rclpy refuses, and so does the node, naming the path.
    env = secured_env(**enforce, ROS_SECURITY_KEYSTORE="/nonexistent")
    peer = subprocess.run([sys.executable, "-c", "import rclpy; rclpy.init(); rclpy.create_node('peer')"],
                          env=env, capture_output=True, text=True, timeout=60)
    assert peer.returncode != 0, "rclpy itself refuses under Enforce without a keystore"
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=30)
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "Enforce" in p.stderr and "no enclave / in keystore /nonexistent" in p.stderr, p.stderr
    # An enclave in the shape sros2 writes, but incomplete: the missing
    # files are named. Complete but not certificates: the DDS Security
    # plugins refuse it, and the node says which file they could not read.
    enclave = tmp_path / "keystore" / "enclaves" / "rig" / "sim"
    enclave.mkdir(parents=True)
    for f in ("identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem"):
        (enclave / f).write_text("-")
    env = secured_env(**enforce, ROS_SECURITY_KEYSTORE=str(tmp_path / "keystore"))
    p = subprocess.run(cmd + ["--enclave", "/rig/sim"], env=env, capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and "lacks governance.p7s, permissions.p7s" in p.stderr, p.stderr
    for f in ("governance.p7s", "permissions.p7s"):
        (enclave / f).write_text("-")
    p = subprocess.run(cmd + ["--enclave", "/rig/sim"], env=env, capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and "the DDS Security plugins refused the enclave" in p.stderr \
        and "Cannot read X.509 Certificate" in p.stderr, p.stderr


def test_a_secured_node_is_invisible_and_deaf_to_an_unsecured_rclpy_peer(ros, tmp_path):
    """The node secured by an enclave of a keystore made as sros2 makes it
    (its governance admits authenticated participants only). An rclpy peer
    without security, as every rclpy here is (docs/reliability.md), sees
    none of its endpoints, gets none of its data, and what it publishes
    never reaches it: NaN torques it sends would each be counted as
    rejected. The node runs all along (its --status line moves). That it
    does talk to a secured peer is tests/secure_node.rs. 5 s is many times
    the loopback discovery (~0.1 s) and the first secured sample (~1 s)."""
    ns = "/t_secured"
    ks = tmp_path / "keystore"
    made = subprocess.run([str(ROOT / "scripts/make_keystore.sh"), str(ks), "/rig/sim", "node", ns],
                          capture_output=True, text=True, timeout=60)
    assert made.returncode == 0, made.stderr
    env = secured_env(ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Enforce", ROS_SECURITY_KEYSTORE=str(ks))
    proc = subprocess.Popen([str(NODE), "--status", "--ros-args", "--enclave", "/rig/sim", "--params-file",
                             str(ROOT / "params/default.yaml"), "-r", f"__ns:={ns}"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err = bytearray()
    reader = threading.Thread(target=lambda: [err.extend(c) for c in iter(lambda: proc.stderr.read1(4096), b"")],
                              daemon=True)
    reader.start()
    try:
        bits = ros.collect(BitState, f"{ns}/bit_state")
        torque = ros.node.create_publisher(SurfaceTorque, f"{ns}/surface_torque", 10)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline:
            torque.publish(SurfaceTorque(torque=float("nan")))
            ros.spin_for(0.1)
        assert proc.poll() is None, bytes(err).decode(errors="replace")
        assert not bits, f"{len(bits)} bit states reached an unauthenticated peer"
        assert ros.node.count_publishers(f"{ns}/bit_state") == 0
        assert torque.get_subscription_count() == 0
        assert ("drillstring_sim", ns) not in ros.node.get_node_names_and_namespaces()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=15)
        reader.join(timeout=5)
    assert proc.returncode == 0, bytes(err).decode(errors="replace")
    lines = [line for line in bytes(err).decode(errors="replace").split("\r") if line.startswith("t ")]
    assert lines, bytes(err).decode(errors="replace")
    last = lines[-1]
    assert float(last.split()[1]) > 2.0, last
    assert "rejected 0 " in last, last


def test_under_permissive_the_node_runs_unsecured_and_says_so(ros, tmp_path):
    env = secured_env(ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Permissive",
                      ROS_SECURITY_KEYSTORE="/nonexistent")
    ns = "/t_permissive"
    proc = subprocess.Popen([str(NODE), "--ros-args", "--params-file", str(ROOT / "params/default.yaml"),
                             "-r", f"__ns:={ns}"], env=env, stderr=subprocess.PIPE, text=True)
    try:
        bits = ros.collect(BitState, f"{ns}/bit_state", matched=True)
        ros.spin_until(lambda: bits, 20.0, "a bit state from the unsecured node")
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=15)
    err = proc.stderr.read()
    assert "running unsecured" in err and "/nonexistent" in err, err
