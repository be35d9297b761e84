"""rclpy drives the built drillstring node over DDS and checks physics and
behaviour through its topics and services. Every wait is bounded; nothing
relies on a fixed sleep for discovery."""

import math
import subprocess
import time

import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter

from diagnostic_msgs.msg import DiagnosticArray
from drillstring_sim.msg import (BitState, HookLoad, SpanLateralDisplacement, StabilizerReactions,
                                 SurfaceState, SurfaceTorque, VardCommand)
from drillstring_sim.srv import StepSimulation
from rcl_interfaces.msg import Log
from rcl_interfaces.srv import GetParameters, SetParameters
from rosgraph_msgs.msg import Clock
from std_srvs.srv import SetBool, Trigger

from conftest import NODE, ROOT, QOS


def t(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def diag_value(msgs, key):
    if not msgs:
        return None
    for kv in msgs[-1].status[0].values:
        if kv.key == key:
            return kv.value
    return None


def phasors(times, x, freqs):
    """Least-squares amplitudes and phases of the components of x at the
    given frequencies (Hz), fitted jointly, so that gaps in the samples do
    not leak one line into another."""
    times, x = np.asarray(times), np.asarray(x)
    cols = [np.ones_like(times)]
    for f in freqs:
        cols += [np.cos(2 * np.pi * f * times), np.sin(2 * np.pi * f * times)]
    c, *_ = np.linalg.lstsq(np.column_stack(cols), x, rcond=None)
    return [(math.hypot(c[1 + 2 * k], c[2 + 2 * k]), math.atan2(-c[2 + 2 * k], c[1 + 2 * k]))
            for k in range(len(freqs))]


def phasor(times, x, f):
    """Least-squares amplitude and phase of the component of x at f Hz."""
    return phasors(times, x, [f])[0]


def wait_for_publisher(ros, topic, timeout=20.0):
    ros.spin_until(lambda: ros.node.count_publishers(topic) > 0, timeout, f"a publisher on {topic}")


def publisher(ros, msg_type, topic):
    """A publisher that the node has matched (so nothing sent is lost)."""
    pub = ros.node.create_publisher(msg_type, topic, QOS)
    ros.spin_until(lambda: pub.get_subscription_count() > 0, 20.0, f"the node subscribing to {topic}")
    return pub


def test_node_and_topics_are_in_the_ros_graph_with_their_types(ros, start_node):
    n = start_node()
    wait_for_publisher(ros, n.topic("bit_state"))
    ros.spin_until(lambda: ("drillstring_sim", n.namespace) in ros.node.get_node_names_and_namespaces(),
                   20.0, "the node in the graph")
    expected = {
        n.topic("bit_state"): "drillstring_sim/msg/BitState",
        n.topic("span_lateral_displacement"): "drillstring_sim/msg/SpanLateralDisplacement",
        n.topic("stabilizer_reactions"): "drillstring_sim/msg/StabilizerReactions",
        n.topic("surface_state"): "drillstring_sim/msg/SurfaceState",
        n.topic("surface_torque"): "drillstring_sim/msg/SurfaceTorque",
        n.topic("hook_load"): "drillstring_sim/msg/HookLoad",
        n.topic("vard_command"): "drillstring_sim/msg/VardCommand",
        n.topic("speed_setpoint"): "drillstring_sim/msg/SpeedSetpoint",
        n.topic("drilling_kpis"): "drillstring_sim/msg/DrillingKpis",
        n.topic("drawworks_command"): "drillstring_sim/msg/DrawworksCommand",
        n.topic("incidents"): "drillstring_sim/msg/Incident",
        "/clock": "rosgraph_msgs/msg/Clock",
        "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    }

    def all_there():
        found = dict(ros.node.get_topic_names_and_types())
        return all(name in found and kind in found[name] for name, kind in expected.items())

    ros.spin_until(all_there, 20.0, "every topic with its type")
    services = dict(ros.node.get_service_names_and_types())
    for name, kind in [("reset", "std_srvs/srv/Trigger"), ("pause", "std_srvs/srv/SetBool"),
                       ("step", "drillstring_sim/srv/StepSimulation"),
                       ("inject_incident", "drillstring_sim/srv/InjectIncident")]:
        ros.spin_until(lambda: kind in dict(ros.node.get_service_names_and_types()).get(n.topic(name), []),
                       20.0, f"service {name}")
    # Every message field decodes with the rosidl-generated class and the
    # spans and stabilizers are those of the default 3-span BHA.
    spans = ros.collect(SpanLateralDisplacement, n.topic("span_lateral_displacement"))
    stabs = ros.collect(StabilizerReactions, n.topic("stabilizer_reactions"))
    surf = ros.collect(SurfaceState, n.topic("surface_state"))
    ros.spin_until(lambda: spans and stabs and surf, 20.0, "outputs")
    s = spans[-1]
    assert [(sp.top_depth, sp.bottom_depth) for sp in s.spans] == [(0.0, 20.0), (20.0, 30.0), (30.0, 59.0), (59.0, 60.0)]
    assert sum(len(sp.x) for sp in s.spans) == 30
    assert [st.depth for st in stabs[-1].stabilizers] == [20.0, 30.0, 59.0]
    assert s.header.frame_id == "hole"


def run_when_matched(ros, n, topics):
    """Subscribes to topics of a paused node, then sets it running."""
    lists = [ros.collect(kind, name, matched=True) for kind, name in topics]
    assert ros.call(SetBool, n.topic("pause"), SetBool.Request(data=False)).success
    return lists


def test_5000_nm_spins_the_collar_up_at_69_27_rad_per_s2_in_bit_state(ros, start_node):
    n = start_node("params/thesis_spin_up.yaml", ["node.real_time_factor:=4.0", "node.start_paused:=true"])
    (bits,) = run_when_matched(ros, n, [(BitState, n.topic("bit_state"))])
    ros.spin_until(lambda: bits and t(bits[-1].header.stamp) > 2.0, 30.0, "2 s of sim time")
    pts = [(t(m.header.stamp), m.angular_velocity) for m in bits if 0.5 <= t(m.header.stamp) <= 2.0]
    assert len(pts) > 100
    slope = np.polyfit(*zip(*pts), 1)[0]
    # Thesis 4.2.1: 5000 / 72.18 = 69.27; the offline test holds 0.05 %.
    assert abs(slope / 69.27 - 1) < 5e-4, slope


def test_vard_command_puts_its_frequency_into_the_bit_axial_motion(ros, start_node):
    n = start_node("params/thesis_vard.yaml",
                   ["vard.enabled:=false", "node.publish_rate:=1000.0", "node.start_paused:=true"])
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    pub = publisher(ros, VardCommand, n.topic("vard_command"))
    pub.publish(VardCommand(enabled=True, amplitude=10000.0, frequency=100.0))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "1", 20.0, "the command accepted")
    # Latched while paused: every step from here on has the tool running.
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=1500))
    assert r.success, r.message
    ros.spin_until(lambda: bits and t(bits[-1].header.stamp) >= 1.5 - 1e-9, 30.0, "1.5 s of bit states")
    window = [(t(m.header.stamp), m.axial_position) for m in bits if t(m.header.stamp) >= 0.5]
    times, z = zip(*window)
    # Every 1 ms sample of 1 s arrives (stepping on request is lossless).
    assert len(window) >= 1000, len(window)
    fit = phasors(times, z, [100.0, 21.2, 40.0, 70.0, 130.0, 160.0])
    a100, others = fit[0][0], [a for a, _ in fit[2:]]
    # Offline the line is 1.2e-5 m and 100x above its neighbours.
    assert a100 > 5e-6 and a100 > 20 * max(others), (a100, others)


def test_unbalanced_rotation_loads_the_near_bit_stabilizer_at_the_rotation_frequency(ros, start_node):
    n = start_node("params/thesis_unbalance.yaml",
                   ["node.real_time_factor:=4.0", "node.publish_rate:=50.0", "node.start_paused:=true"])
    (stabs,) = run_when_matched(ros, n, [(StabilizerReactions, n.topic("stabilizer_reactions"))])
    ros.spin_until(lambda: stabs and t(stabs[-1].header.stamp) >= 8.0, 30.0, "8 s of reactions")
    w = [m for m in stabs if t(m.header.stamp) >= 4.0]
    times = [t(m.header.stamp) for m in w]
    near_bit = [m.stabilizers[2] for m in w]
    assert near_bit[0].depth == 59.0
    fx = [s.fx for s in near_bit]
    fy = [s.fy for s in near_bit]
    f_rot = 10.0 / (2 * math.pi)
    (ax, px), (ay, py) = phasor(times, fx, f_rot), phasor(times, fy, f_rot)
    # The rotating unbalance is carried by the stabilizer next to it: a
    # reaction of constant size turning with the bit (x and y a quarter
    # period apart), far larger than any other component.
    assert ax > 10.0 and abs(ay / ax - 1) < 0.02, (ax, ay)
    lag = (px - py) % (2 * math.pi)
    assert abs(lag - math.pi / 2) < math.radians(2), math.degrees(lag)
    assert all(s.in_contact for s in near_bit)
    mags = [s.magnitude for s in near_bit]
    assert max(mags) - min(mags) < 0.1 * np.mean(mags)


def test_clock_advances_with_the_stamps_and_the_rates(ros, start_node):
    n = start_node(overrides=["node.publish_rate:=50.0", "node.clock_rate:=100.0"])
    clocks = ros.collect(Clock, "/clock")
    bits = ros.collect(BitState, n.topic("bit_state"))
    ros.spin_until(lambda: len(clocks) > 150 and len(bits) > 75, 30.0, "clock and state")
    wall0, sim0 = time.monotonic(), t(clocks[-1].clock)
    ros.spin_for(2.0)
    wall1, sim1 = time.monotonic(), t(clocks[-1].clock)
    ct = np.array([t(c.clock) for c in clocks])
    bt = np.array([t(b.header.stamp) for b in bits])
    # Rates in sim time: /clock every 10 ms, state every 20 ms, to the ns.
    assert np.all(np.abs(np.diff(ct) - 0.01) < 1e-9), np.diff(ct)[:5]
    assert np.all(np.abs(np.diff(bt) - 0.02) < 1e-9)
    # Every state stamp is a /clock instant (both are on the step grid).
    # Only stamps inside the span of /clock received: the two topics arrive
    # independently, so the newest state may be here before its /clock.
    inside = bt[(bt >= ct.min()) & (bt <= ct.max())]
    assert len(inside) > 70, (len(inside), len(bt))
    assert set(np.round(inside, 6)) <= set(np.round(ct, 6))
    # Real-time factor 1: sim time follows the wall clock (10 % for load).
    assert abs((sim1 - sim0) / (wall1 - wall0) - 1.0) < 0.1


def fields(m):
    return [getattr(m, f) for f in m.get_fields_and_field_types() if f != "header"] + [t(m.header.stamp)]


class BitsAfter:
    """The messages of a live list from an index on (the list grows)."""

    def __init__(self, live, start):
        self.live, self.start = live, start

    def __len__(self):
        return len(self.live) - self.start

    def __getitem__(self, i):
        if isinstance(i, slice):
            return self.live[self.start:][i]
        return self.live[self.start + i] if i >= 0 else self.live[i]


def test_pause_step_and_reset_give_bit_for_bit_repeatable_outputs(ros, start_node):
    n = start_node(overrides=["node.start_paused:=true"])
    all_bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    ros.spin_for(1.0)
    # Only the state at t = 0, which the node publishes as it starts (this
    # reader has it if it matched before that), comes while paused.
    assert all(t(m.header.stamp) == 0.0 for m in all_bits), "nothing else is published while paused"
    bits = BitsAfter(all_bits, len(all_bits))
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=500))
    assert r.success and abs(r.sim_time - 0.5) < 1e-12, r
    ros.spin_until(lambda: len(bits) >= 50, 20.0, "50 states")
    first = [fields(m) for m in bits[:50]]
    assert t(bits[0].header.stamp) == pytest.approx(0.01, abs=1e-9)
    assert t(bits[49].header.stamp) == pytest.approx(0.5, abs=1e-9)
    r = ros.call(Trigger, n.topic("reset"), Trigger.Request())
    assert r.success, r.message
    ros.spin_until(lambda: len(bits) >= 51, 20.0, "the reset state")
    assert t(bits[50].header.stamp) == 0.0
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=500))
    assert r.success
    ros.spin_until(lambda: len(bits) >= 101, 20.0, "50 more states")
    assert [fields(m) for m in bits[51:101]] == first
    # Stepping while running is refused; pause and resume work.
    assert ros.call(SetBool, n.topic("pause"), SetBool.Request(data=False)).success
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=1))
    assert not r.success and "paused" in r.message
    assert ros.call(SetBool, n.topic("pause"), SetBool.Request(data=True)).success


def test_bad_commands_are_rejected_with_a_warning_and_the_last_good_input_stays(ros, start_node):
    n = start_node("params/thesis_spin_up.yaml", ["node.start_paused:=true"])
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    logs = ros.collect(Log, "/rosout")
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    torque = publisher(ros, SurfaceTorque, n.topic("surface_torque"))
    hook = publisher(ros, HookLoad, n.topic("hook_load"))
    vard = publisher(ros, VardCommand, n.topic("vard_command"))
    torque.publish(SurfaceTorque(torque=float("nan")))
    torque.publish(SurfaceTorque(torque=1.0e9))
    hook.publish(HookLoad(load=-5.0))
    vard.publish(VardCommand(enabled=True, amplitude=1000.0, frequency=-1.0))
    ros.spin_until(lambda: diag_value(diags, "rejected_inputs") == "4", 20.0, "4 rejections counted")
    assert diag_value(diags, "rejected_surface_torque") == "2"
    text = "\n".join(m.msg for m in logs if m.level == 30)
    ros.spin_until(lambda: sum(1 for m in logs if m.level == 30) >= 4, 20.0, "4 rosout warnings")
    text = "\n".join(m.msg for m in logs if m.level == 30)
    for needle in ["surface_torque.torque = NaN", "surface_torque.torque = 1000000000.0",
                   "hook_load.load = -5.0", "vard_command.frequency = -1.0"]:
        assert needle in text, (needle, text)
    # The state is intact and the parameter's 5000 N m still drives it.
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=1500))
    assert r.success
    ros.spin_until(lambda: bits and t(bits[-1].header.stamp) >= 1.5 - 1e-9, 20.0, "states")
    pts = [(t(m.header.stamp), m.angular_velocity) for m in bits if t(m.header.stamp) >= 0.5]
    assert all(math.isfinite(v) for _, v in pts)
    assert abs(np.polyfit(*zip(*pts), 1)[0] / 69.27 - 1) < 1e-3
    # A good command is taken: half the torque, half the acceleration.
    torque.publish(SurfaceTorque(torque=2500.0))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "1", 20.0, "the good command")
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=1500))
    ros.spin_until(lambda: t(bits[-1].header.stamp) >= 3.0 - 1e-9, 20.0, "states")
    pts = [(t(m.header.stamp), m.angular_velocity) for m in bits if t(m.header.stamp) >= 2.0]
    assert abs(np.polyfit(*zip(*pts), 1)[0] / (69.27 / 2) - 1) < 1e-3


@pytest.mark.parametrize("args,needles", [
    (["-p", "string.inner_diameter:=0.5"], ["string.inner_diameter", "0.5", "outer_diameter"]),
    (["-p", "string.segmnts:=20"], ["string.segmnts", "string.segments"]),
    (["-p", "string.segments:=0"], ["string.segments", "0", "[2, 5000]"]),
    # A top-drive gain past what the drive's loop holds at the 1 ms step:
    # refused on its key, with the stable band named.
    (["-p", "top_drive.enabled:=true", "-p", "top_drive.stiff_p:=1.0e9"],
     ["top_drive.stiff_p", "1000000000.0", "unstable", "stable for P in ("]),
])
def test_bad_parameters_exit_non_zero_before_any_dds_traffic(args, needles):
    cmd = [str(NODE), "--ros-args", "--params-file", str(ROOT / "params/default.yaml"), *args]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
    assert p.returncode != 0
    for needle in needles:
        assert needle in p.stderr, p.stderr


def test_bad_params_file_exits_with_the_file_and_reason(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("drillstring_sim:\n  ros__parameters:\n    stabilizers:\n      depths: [20.0, 75.0]\n")
    p = subprocess.run([str(NODE), "--ros-args", "--params-file", str(bad)], capture_output=True, text=True, timeout=30)
    assert p.returncode != 0 and "stabilizers.depths" in p.stderr and "75.0" in p.stderr, p.stderr
    p = subprocess.run([str(NODE), "--ros-args", "--params-file", str(tmp_path / "none.yaml")],
                       capture_output=True, text=True, timeout=30)
    assert p.returncode != 0 and "none.yaml" in p.stderr


def test_a_use_sim_time_node_follows_clock(ros, start_node):
    n = start_node(overrides=["node.real_time_factor:=0.5"])
    follower = rclpy.create_node("sim_time_follower", parameter_overrides=[Parameter("use_sim_time", value=True)])
    ros.executor.add_node(follower)
    try:
        clocks = ros.collect(Clock, "/clock")
        ros.spin_until(lambda: len(clocks) > 20, 20.0, "/clock")
        ros.spin_until(lambda: follower.get_clock().now().nanoseconds > 0, 20.0, "the follower's clock")
        for _ in range(5):
            ros.spin_for(0.2)
            now = follower.get_clock().now().nanoseconds * 1e-9
            latest = t(clocks[-1].clock)
            # The follower's time is the latest /clock it has taken: the two
            # subscriptions share one executor but may be a message or two
            # apart (10 ms each).
            assert abs(now - latest) <= 0.0201, (now, latest)
        assert t(clocks[-1].clock) > 0.5
    finally:
        ros.executor.remove_node(follower)
        follower.destroy_node()


def test_parameters_are_served_and_only_the_real_time_factor_changes(ros, start_node):
    n = start_node()
    service = f"{n.namespace}/drillstring_sim"
    r = ros.call(GetParameters, f"{service}/get_parameters",
                 GetParameters.Request(names=["string.segments", "simulation.time_step", "stabilizers.depths"]))
    assert r.values[0].integer_value == 30
    assert r.values[1].double_value == 0.001
    assert list(r.values[2].double_array_value) == [20.0, 30.0, 59.0]
    req = SetParameters.Request(parameters=[Parameter("node.real_time_factor", value=2.0).to_parameter_msg(),
                                            Parameter("string.segments", value=40).to_parameter_msg()])
    r = ros.call(SetParameters, f"{service}/set_parameters", req)
    assert r.results[0].successful, r.results[0].reason
    assert not r.results[1].successful and "restart" in r.results[1].reason
    clocks = ros.collect(Clock, "/clock")
    ros.spin_until(lambda: len(clocks) > 20, 20.0, "/clock")
    ros.spin_for(0.5)
    wall0, sim0 = time.monotonic(), t(clocks[-1].clock)
    ros.spin_for(2.0)
    rate = (t(clocks[-1].clock) - sim0) / (time.monotonic() - wall0)
    assert abs(rate - 2.0) < 0.2, rate
