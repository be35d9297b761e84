"""Recording: the node records every input and output into a rosbag2 MCAP
bag that tools the project did not write (rosbags, mcap) read back; SIGINT
and SIGTERM finish it; after SIGKILL `drillstring_sim bag repair` completes
it; a write failure (full disk) is reported at once and fails the exit; the
offline simulator replays the recorded inputs and reproduces the recorded
outputs bit for bit."""

import signal
import subprocess
import time
from pathlib import Path

import json

import pytest
import yaml
from mcap.stream_reader import StreamReader
from mcap.records import Channel as McapChannel, Message as McapMessage
from rosbags.highlevel import AnyReader

from drillstring_sim.msg import BitState, SurfaceState, SurfaceTorque, VardCommand
from drillstring_sim.srv import StepSimulation
from std_srvs.srv import SetBool

from conftest import ROOT, PREFIX, VENV, QOS
from test_node import publisher, diag_value, t
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Log

SIM = PREFIX / "lib" / "drillstring_sim" / "drillstring_sim"


def read_bag(path):
    """Per topic: list of (log time ns, raw CDR, decoded message), via rosbags."""
    out = {}
    with AnyReader([Path(path)]) as reader:
        for conn, stamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((stamp, bytes(raw), reader.deserialize(raw, conn.msgtype)))
    return out


def rosidl_hash(type_name):
    """The RIHS01 hash rosidl generated for a type (its type description file)."""
    pkg, kind, name = type_name.split("/")
    for prefix in (PREFIX, VENV):
        f = prefix / "share" / pkg / kind / f"{name}.json"
        if f.exists():
            hashes = json.loads(f.read_text())["type_hashes"]
            return next(h["hash_string"] for h in hashes if h["type_name"] == type_name)
    raise AssertionError(f"no rosidl type description for {type_name}")


def recorded_run(ros, start_node, tmp_path, stop_signal):
    """A paused node recording; inputs sent; 2000 steps; stopped by signal."""
    bag = tmp_path / "bag"
    n = start_node("params/default.yaml",
                   ["node.record:=true", f"node.record_path:={bag}", "node.start_paused:=true",
                    "node.publish_rate:=100.0"])
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    surf = ros.collect(SurfaceState, n.topic("surface_state"), matched=True)
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    torque = publisher(ros, SurfaceTorque, n.topic("surface_torque"))
    vard = publisher(ros, VardCommand, n.topic("vard_command"))
    torque.publish(SurfaceTorque(torque=4000.0))
    vard.publish(VardCommand(enabled=True, amplitude=5000.0, frequency=80.0))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "2", 20.0, "both inputs accepted")
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=1000))
    assert r.success
    torque.publish(SurfaceTorque(torque=2000.0))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "3", 20.0, "the third input")
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=1000))
    assert r.success
    # The state at t = 0 is published as the node starts: a reader that
    # matched before that has it too; it is left out on both sides.
    after_start = lambda ms: [m for m in ms if (m.header.stamp.sec, m.header.stamp.nanosec) > (0, 0)]  # noqa: E731
    ros.spin_until(lambda: len(after_start(bits)) >= 200 and len(after_start(surf)) >= 200, 20.0, "every state")
    n.proc.send_signal(stop_signal)
    assert n.proc.wait(timeout=30) == 0, n.proc.stderr.read()
    return n, bag, after_start(bits), after_start(surf)


@pytest.mark.parametrize("stop_signal", [signal.SIGINT, signal.SIGTERM])
def test_a_stopped_node_leaves_a_complete_bag_with_everything_it_published(ros, start_node, tmp_path, stop_signal):
    n, bag, bits, surf = recorded_run(ros, start_node, tmp_path, stop_signal)
    assert (bag / "metadata.yaml").exists()
    topics = read_bag(bag)
    # The bag also holds the state published at t = 0 (as the node starts,
    # maybe before any subscriber matched); after it, exactly what rclpy
    # received.
    rec_bits = [m for ts, raw, m in topics[n.topic("bit_state")] if ts > 0]
    rec_surf = [m for ts, raw, m in topics[n.topic("surface_state")] if ts > 0]
    assert len(rec_bits) == len(bits) == 200
    assert len(rec_surf) == len(surf) == 200
    for a, b in zip(rec_bits, bits):
        assert (a.header.stamp.sec, a.header.stamp.nanosec) == (b.header.stamp.sec, b.header.stamp.nanosec)
        assert (a.angular_velocity, a.axial_position, a.lateral_x, a.wob) == \
            (b.angular_velocity, b.axial_position, b.lateral_x, b.wob)
    for a, b in zip(rec_surf, surf):
        assert (a.applied_torque, a.hook_load, a.rotation_speed) == (b.applied_torque, b.hook_load, b.rotation_speed)
    # Inputs, at the sim time they took effect.
    torques = [(ts, m.torque) for ts, raw, m in topics[n.topic("surface_torque")]]
    assert torques == [(0, 4000.0), (1_000_000_000, 2000.0)]
    assert [m.frequency for ts, raw, m in topics[n.topic("vard_command")]] == [80.0]
    # /clock every 10 ms of sim time, /diagnostics stamped in sim time.
    clocks = [ts for ts, raw, m in topics["/clock"]]
    assert clocks == sorted(clocks) and clocks[-1] == 2_000_000_000
    assert "/diagnostics" in topics
    # The shape markers for RViz / Foxglove, at node.marker_rate (10 Hz of
    # sim time) from the state at t = 0, decoded from the bag's own schema.
    marks = [(ts, m) for ts, raw, m in topics[n.topic("shape_markers")]]
    assert [ts for ts, _ in marks] == [k * 100_000_000 for k in range(21)]
    for ts, m in marks:
        assert [k.ns for k in m.markers] == ["string", "stabilizers", "contact_forces", "hole_wall"]
        assert len(m.markers[0].points) == 30 and len(m.markers[1].points) == 3
    # Every topic carries its type's hash, rosidl's, where rosbag2 puts it:
    # metadata.yaml and the MCAP channel's metadata.
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    recorded = {t["topic_metadata"]["name"]: t["topic_metadata"] for t in meta["topics_with_message_count"]}
    assert set(recorded) == set(topics)
    for name, t in recorded.items():
        assert t["type_description_hash"] == rosidl_hash(t["type"]), name
    mcap_file = next(bag.glob("*.mcap"))
    with open(mcap_file, "rb") as f:
        channels = [r for r in StreamReader(f, skip_magic=False).records if isinstance(r, McapChannel)]
    assert {c.topic for c in channels} == set(recorded)
    for c in channels:
        assert c.metadata["topic_type_hash"] == recorded[c.topic]["type_description_hash"], c.topic
    # The offered QoS is what the node's endpoints have (src/topics.rs:
    # outputs keep 100 so bursts reach reliable readers whole, /clock 1,
    # /diagnostics 10, inputs 10), in both places rosbag2 keeps it.
    depth = {name: t["offered_qos_profiles"][0]["depth"] for name, t in recorded.items()}
    assert depth[n.topic("bit_state")] == depth[n.topic("surface_state")] == 100
    assert depth["/clock"] == 1 and depth["/diagnostics"] == 10
    assert depth[n.topic("surface_torque")] == 10
    for c in channels:
        offered = yaml.safe_load(c.metadata["offered_qos_profiles"])
        assert offered == recorded[c.topic]["offered_qos_profiles"], c.topic


def test_replaying_the_recorded_inputs_reproduces_the_outputs_bit_for_bit(ros, start_node, tmp_path):
    n, bag, bits, surf = recorded_run(ros, start_node, tmp_path, signal.SIGINT)
    replay = tmp_path / "replay.mcap"
    p = subprocess.run([str(SIM), "simulate", "--params", str(ROOT / "params/default.yaml"),
                        "--set", "node.publish_rate=100.0", "--inputs", str(bag), "--duration", "2.0",
                        "--output", str(replay), "--namespace", n.namespace],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    recorded, replayed = read_bag(bag), read_bag(tmp_path / "replay")
    for name in ["bit_state", "span_lateral_displacement", "stabilizer_reactions", "surface_state",
                 "shape_markers", "surface_torque", "vard_command"]:
        topic = n.topic(name)
        a = [(ts, raw) for ts, raw, m in recorded[topic]]
        b = [(ts, raw) for ts, raw, m in replayed[topic]]
        assert len(a) == len(b) > 0, (topic, len(a), len(b))
        assert a == b, f"{topic} differs"
    assert [(ts, raw) for ts, raw, m in recorded["/clock"]] == [(ts, raw) for ts, raw, m in replayed["/clock"]]


def test_a_killed_recording_is_repaired_and_opens_in_rosbags(ros, start_node, tmp_path):
    bag = tmp_path / "killed"
    n = start_node("params/default.yaml", ["node.record:=true", f"node.record_path:={bag}",
                                           "node.real_time_factor:=2.0"])
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    # Run about 3 s of wall time, so that chunks fill and the writer's
    # once-a-second flush has happened several times.
    ros.spin_until(lambda: bits and t(bits[-1].header.stamp) > 6.0, 30.0, "6 s of sim time")
    n.proc.send_signal(signal.SIGKILL)
    n.proc.wait(timeout=10)
    files = list(bag.glob("*.mcap"))
    assert len(files) == 1
    # The metadata is kept current at each flush: it counts what was
    # durable then, never more than the file holds.
    counted = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]["message_count"]
    raw = []
    with open(files[0], "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, McapMessage):
                    raw.append((record.log_time, bytes(record.data)))
        except Exception:
            pass  # the tail after the last complete record is cut
    assert 0 < counted <= len(raw), (counted, len(raw))
    # Unfinished, rosbags cannot open it; repaired, it can, with every
    # message the file held (the 2x real-time run reached 6 s, the flush
    # at most 1 s wall before the kill keeps at least the first 3 s).
    with pytest.raises(Exception):
        read_bag(bag)
    out = subprocess.run([str(SIM), "bag", "repair", str(bag)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "damaged" in out.stdout, out.stdout
    repaired = read_bag(bag)
    back = sorted((ts, data) for msgs in repaired.values() for ts, data, _ in msgs)
    assert back == sorted(raw), "the repaired bag holds exactly what the killed file held whole"
    assert max(ts for ts, _ in back) >= 3_000_000_000
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == len(back)
    assert set(repaired) == {tm["topic_metadata"]["name"] for tm in info["topics_with_message_count"]}


def test_a_recording_write_failure_is_reported_at_once_and_the_exit_is_non_zero(ros, start_node, tmp_path):
    """A full disk, made with a file size limit (the write fails with EFBIG
    as it would with ENOSPC): rosout ERROR and /diagnostics at once, the
    simulation runs on, the exit status is non-zero."""
    import resource

    limit = 300_000

    def small_disk():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    bag = tmp_path / "full"
    logs = ros.collect(Log, "/rosout")
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    n = start_node("params/default.yaml", ["node.record:=true", f"node.record_path:={bag}",
                                           "node.publish_rate:=500.0"], preexec_fn=small_disk)
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    errors = lambda: [m for m in logs if m.level == 40 and "recording" in m.msg]
    ros.spin_until(errors, 30.0, "a rosout ERROR about the recording")
    assert "too large" in errors()[0].msg, errors()[0].msg
    failed_at = t(bits[-1].header.stamp) if bits else 0.0

    def recorder_error():
        for d in diags[-3:]:
            for s in d.status:
                if s.name.endswith(": recorder") and s.level == DiagnosticStatus.ERROR:
                    return s
        return None

    ros.spin_until(recorder_error, 10.0, "/diagnostics reporting the recorder's failure")
    assert "too large" in recorder_error().message
    # The plant runs on: another simulated second goes by.
    ros.spin_until(lambda: bits and t(bits[-1].header.stamp) > failed_at + 1.0, 20.0, "the simulation going on")
    assert len(errors()) == 1, "the failure is reported once, not per message"
    assert n.stop() != 0
    assert "recording failed" in n.proc.stderr.read()
    assert (bag / "metadata.yaml").exists()
