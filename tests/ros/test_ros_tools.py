"""What the ROS 2 command-line tools do against the node, done with rclpy
the way they do it: list and describe every parameter (`ros2 param list`,
`describe`, `dump`), a new client process per service call, one type per
topic (`ros2 topic echo /clock`, `ros2 bag record -a`), params files as
written for rcl (use_sim_time, qos_overrides, wildcard node sections), and
the rosout logger name."""

import math
import os
import subprocess
import sys
import textwrap
import time

import pytest

import rclpy
from rclpy.parameter import Parameter

from rcl_interfaces.msg import Log, ParameterType
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from drillstring_sim.msg import BitState

from conftest import NODE, PREFIX, ROOT, VENV, QOS


def wait_for_service_node(ros, n):
    """The node's parameter services are up (the node is fully started)."""
    ros.call(GetParameters, f"{n.namespace}/drillstring_sim/get_parameters",
             GetParameters.Request(names=["string.segments"]))


def test_list_and_describe_every_parameter(ros, start_node):
    n = start_node("params/thesis_unbalance.yaml")
    service = f"{n.namespace}/drillstring_sim"
    listed = ros.call(ListParameters, f"{service}/list_parameters", ListParameters.Request())
    names = list(listed.result.names)
    # Every key of the schema is listed (the reply is ~2 KB: it is sent in
    # fragments, which never reached Fast DDS before the RustDDS fix).
    assert len(names) > 70 and "string.segments" in names and "use_sim_time" in names, names
    values = ros.call(GetParameters, f"{service}/get_parameters", GetParameters.Request(names=names)).values
    assert len(values) == len(names) and all(v.type != ParameterType.PARAMETER_NOT_SET for v in values)
    described = ros.call(DescribeParameters, f"{service}/describe_parameters",
                         DescribeParameters.Request(names=names)).descriptors
    assert [d.name for d in described] == names
    by_name = {d.name: d for d in described}
    for d in described:
        assert d.description and "not implemented" not in d.description, d
        assert d.read_only == (d.name != "node.real_time_factor"), d.name
        assert d.type == values[names.index(d.name)].type
    seg = by_name["string.segments"]
    assert (seg.integer_range[0].from_value, seg.integer_range[0].to_value) == (2, 5000)
    rtf = by_name["node.real_time_factor"]
    assert (rtf.floating_point_range[0].from_value, rtf.floating_point_range[0].to_value) == (0.0, 1.0e6)
    assert "m" in by_name["string.length"].description and by_name["string.length"].floating_point_range
    assert "one of" in by_name["top.axial"].additional_constraints


CALL_ONCE = textwrap.dedent("""
    import sys, time, rclpy
    from rcl_interfaces.srv import GetParameters
    rclpy.init()
    node = rclpy.create_node("one_call")
    client = node.create_client(GetParameters, sys.argv[1])
    deadline = time.monotonic() + 20
    while not client.service_is_ready() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.01)
    if not client.service_is_ready():
        print("service not ready within 20 s")
        sys.exit(0)
    t0 = time.monotonic()
    future = client.call_async(GetParameters.Request(names=["string.segments"]))
    while not future.done() and time.monotonic() < t0 + 20:
        rclpy.spin_once(node, timeout_sec=0.01)
    print(time.monotonic() - t0 if future.done() else "no reply within 20 s")
""")


def test_first_service_call_of_a_new_process_is_fast(ros, start_node):
    n = start_node()
    wait_for_service_node(ros, n)
    latencies = []
    for _ in range(6):
        # A new process per call, as every `ros2 param get` is.
        p = subprocess.run([sys.executable, "-c", CALL_ONCE, f"{n.namespace}/drillstring_sim/get_parameters"],
                           capture_output=True, text=True, timeout=60, env=os.environ.copy())
        assert p.returncode == 0, p.stderr
        last = p.stdout.strip().splitlines()[-1]
        assert last[0].isdigit(), last
        latencies.append(float(last))
    # Loopback: discovery is done when the service is ready; what is left is
    # one request and one reply (was 3 s every time: the Fast DDS heartbeat
    # period; then one call in ~60, when the request came before the node
    # matched the client's writer and Fast DDS ignored the node's request to
    # resend it: the node now keeps such a sample and delivers it on the
    # match). The typical call is tens of ms. A request can arrive before
    # the node has discovered the client's reply reader; the reply then waits
    # for that match (it was lost before: the call hung, seen in CI). That
    # wait is one discovery round trip on loopback, so every call stays
    # under 1 s.
    latencies.sort()
    assert latencies[len(latencies) // 2] < 0.1, latencies
    assert latencies[-1] < 1.0, latencies


def test_endpoints_announce_the_type_hashes_rosidl_computes(ros, start_node):
    """Every reader and writer of the node's own message types carries the
    type's RIHS01 hash in discovery (rmw's `typehash=...;` USER_DATA), equal
    to the hash rosidl generated; before, endpoints showed an unset hash.
    The node runs managed, so its lifecycle endpoints are checked too."""
    from test_bag import rosidl_hash
    n = start_node(extra=["--lifecycle"])
    wait_for_service_node(ros, n)
    outputs = ["bit_state", "span_lateral_displacement", "stabilizer_reactions", "surface_state",
               "drilling_kpis", "shape_markers", "drillstring_sim/transition_event", "/clock",
               "/diagnostics", "/rosout", "/parameter_events"]
    inputs = ["surface_torque", "hook_load", "vard_command", "speed_setpoint", "drawworks_command"]
    full = lambda t: t if t.startswith("/") else n.topic(t)  # noqa: E731

    def ours(infos):
        return [i for i in infos if i.node_name == "drillstring_sim" and i.node_namespace == n.namespace]

    def endpoints():
        got = {}
        for t in outputs:
            got[(t, "pub")] = ours(ros.node.get_publishers_info_by_topic(full(t)))
        for t in inputs:
            got[(t, "sub")] = ours(ros.node.get_subscriptions_info_by_topic(full(t)))
        return got

    ros.spin_until(lambda: all(endpoints().values()), 20.0, "the node's endpoints with its node name")
    for (topic, kind), infos in endpoints().items():
        for info in infos:
            h = info.topic_type_hash
            assert h.version == 1, (topic, kind, h.version)
            assert f"RIHS01_{bytes(h.value).hex()}" == rosidl_hash(info.topic_type), (topic, kind, info.topic_type)
    # A service's request reader and reply writer carry the service type's
    # hash (as rmw announces them; the DDS topic names, unmangled).
    services = {"reset": "std_srvs/srv/Trigger", "pause": "std_srvs/srv/SetBool",
                "step": "drillstring_sim/srv/StepSimulation",
                "inject_incident": "drillstring_sim/srv/InjectIncident"}
    # The parameter services ros2-client makes for the node, in its name.
    for p in ["describe_parameters", "get_parameter_types", "get_parameters", "list_parameters",
              "set_parameters", "set_parameters_atomically"]:
        services["drillstring_sim/" + p] = "rcl_interfaces/srv/" + "".join(w.title() for w in p.split("_"))
    # And the lifecycle services (the transition graph has the type of the
    # available transitions, as in rclcpp_lifecycle).
    for p, srv in [("change_state", "ChangeState"), ("get_state", "GetState"),
                   ("get_available_states", "GetAvailableStates"),
                   ("get_available_transitions", "GetAvailableTransitions"),
                   ("get_transition_graph", "GetAvailableTransitions")]:
        services["drillstring_sim/" + p] = "lifecycle_msgs/srv/" + srv
    base = f"{n.namespace}/"

    def service_endpoints(name):
        return (ours(ros.node.get_subscriptions_info_by_topic(f"rq{base}{name}Request", no_mangle=True))
                + ours(ros.node.get_publishers_info_by_topic(f"rr{base}{name}Reply", no_mangle=True)))

    ros.spin_until(lambda: all(len(service_endpoints(s)) == 2 for s in services), 20.0, "the service endpoints")
    for name, srv in services.items():
        for info in service_endpoints(name):
            h = info.topic_type_hash
            assert (h.version, f"RIHS01_{bytes(h.value).hex()}") == (1, rosidl_hash(srv)), (name, info.topic_type)


def test_get_type_description_answers_as_rosidl_describes(ros, start_node):
    """`~/get_type_description` (what `ros2 interface` and Foxglove ask a
    node) gives rosidl's description of the node's types and services, with
    sources; an unknown type or a wrong hash is refused with the reason."""
    import json
    from type_description_interfaces.srv import GetTypeDescription
    from test_bag import rosidl_hash
    n = start_node()
    service = f"{n.namespace}/drillstring_sim/get_type_description"

    def as_dict(t):
        return {"type_name": t.type_name,
                "fields": [{"name": f.name, "type": {"type_id": f.type.type_id, "capacity": f.type.capacity,
                                                      "string_capacity": f.type.string_capacity,
                                                      "nested_type_name": f.type.nested_type_name},
                            "default_value": f.default_value} for f in t.fields]}

    for type_name in ["drillstring_sim/msg/BitState", "drillstring_sim/msg/SpanLateralDisplacement",
                      "drillstring_sim/srv/StepSimulation", "std_srvs/srv/Trigger"]:
        pkg, kind, name = type_name.split("/")
        f = next(p / "share" / pkg / kind / f"{name}.json" for p in (PREFIX, VENV)
                 if (p / "share" / pkg / kind / f"{name}.json").exists())
        expected = json.loads(f.read_text())["type_description_msg"]
        got = ros.call(GetTypeDescription, service, GetTypeDescription.Request(
            type_name=type_name, type_hash=rosidl_hash(type_name), include_type_sources=True))
        assert got.successful, (type_name, got.failure_reason)
        assert as_dict(got.type_description.type_description) == expected["type_description"], type_name
        assert [as_dict(t) for t in got.type_description.referenced_type_descriptions] \
            == expected["referenced_type_descriptions"], type_name
        names = [s.type_name for s in got.type_sources]
        assert names[0] == type_name and len(names) == 1 + len(expected["referenced_type_descriptions"])
        if kind == "msg":  # the .msg file itself
            assert got.type_sources[0].encoding == "msg"
            assert got.type_sources[0].raw_file_contents == (ROOT / "msg" / f"{name}.msg").read_text(), name
    wrong = ros.call(GetTypeDescription, service, GetTypeDescription.Request(
        type_name="drillstring_sim/msg/BitState", type_hash="RIHS01_" + "0" * 64))
    assert not wrong.successful and "mismatch" in wrong.failure_reason, wrong.failure_reason
    unknown = ros.call(GetTypeDescription, service, GetTypeDescription.Request(type_name="nav_msgs/msg/Odometry"))
    assert not unknown.successful and "nav_msgs/msg/Odometry" in unknown.failure_reason


def test_clock_has_one_type(ros, start_node):
    n = start_node()
    wait_for_service_node(ros, n)
    ros.spin_until(lambda: ros.node.count_subscribers(n.topic("surface_torque")) > 0, 20.0, "the node's readers")
    ros.spin_for(0.5)
    types = dict(ros.node.get_topic_names_and_types())
    assert types["/clock"] == ["rosgraph_msgs/msg/Clock"], types["/clock"]
    for name, ts in types.items():
        assert len(ts) == 1, (name, ts)


def test_a_params_file_written_for_rcl_is_accepted(ros, start_node, tmp_path):
    ns_probe = f"/rcl_params_{os.getpid()}"
    params = tmp_path / "rcl.yaml"
    params.write_text(textwrap.dedent(f"""
        /**:
          ros__parameters:
            use_sim_time: true
            qos_overrides:
              {ns_probe}/bit_state:
                publisher:
                  depth: 7
                  reliability: best_effort
        /**/drillstring_sim:
          ros__parameters:
            string:
              segments: 20
        drillstring_sim:
          ros__parameters:
            node:
              real_time_factor: 2.0
    """))
    n = start_node(str(params), namespace=ns_probe)
    service = f"{n.namespace}/drillstring_sim"
    r = ros.call(GetParameters, f"{service}/get_parameters",
                 GetParameters.Request(names=["use_sim_time", "string.segments", "node.real_time_factor",
                                              f"qos_overrides.{ns_probe}/bit_state.publisher.depth"]))
    assert r.values[0].bool_value is True
    assert r.values[1].integer_value == 20
    assert r.values[2].double_value == 2.0
    assert r.values[3].integer_value == 7
    # The override is applied: the node offers bit_state best effort.
    ros.spin_until(lambda: ros.node.get_publishers_info_by_topic(n.topic("bit_state")), 20.0, "bit_state")
    info = ros.node.get_publishers_info_by_topic(n.topic("bit_state"))[0]
    assert info.qos_profile.reliability == rclpy.qos.ReliabilityPolicy.BEST_EFFORT
    # use_sim_time is read-only while running, with the reason.
    req = SetParameters.Request(parameters=[Parameter("use_sim_time", value=False).to_parameter_msg()])
    res = ros.call(SetParameters, f"{service}/set_parameters", req).results[0]
    assert not res.successful and "clock source" in res.reason, res.reason
    # -p use_sim_time:=false is accepted too (launch_ros's SetUseSimTime).
    m = start_node(overrides=["use_sim_time:=false"])
    wait_for_service_node(ros, m)
    assert m.proc.poll() is None


def test_a_bad_qos_override_exits_naming_the_key(tmp_path):
    params = tmp_path / "bad_qos.yaml"
    params.write_text("/**:\n  ros__parameters:\n    qos_overrides:\n      /x/bit_state:\n        publisher:\n          depth: 0\n")
    p = subprocess.run([str(NODE), "--ros-args", "--params-file", str(params)], capture_output=True, text=True, timeout=30)
    assert p.returncode == 2
    assert "qos_overrides./x/bit_state.publisher.depth" in p.stderr and "[1, 10000]" in p.stderr, p.stderr


def test_rosout_logger_name_holds_the_namespace(ros, start_node):
    logs = ros.collect(Log, "/rosout")
    n = start_node()
    expected = n.namespace.strip("/").replace("/", ".") + ".drillstring_sim"
    ros.spin_until(lambda: any(m.name == expected and "running" in m.msg for m in logs), 20.0,
                   f"the running message from logger {expected}")


def test_shape_markers_draw_the_published_shape_and_contacts_for_rviz(ros, start_node):
    """RViz and Foxglove show `shape_markers` (visualization_msgs/MarkerArray):
    the string through the body centres the node publishes, lateral
    magnified by node.marker_lateral_scale, each stabilizer where the string
    is, red exactly while its reaction says in contact, and its reaction
    force drawn at 1 m per 10 kN, and the hole wall as a ring at each
    stabilizer's clearance. With a 0.3 mm clearance the unbalanced collar
    keeps the near-bit stabilizer on the wall and the other two free
    (offline: every sample after 1 s), so both colours and a force line
    appear."""
    from visualization_msgs.msg import Marker, MarkerArray
    from drillstring_sim.msg import SpanLateralDisplacement, StabilizerReactions
    from std_srvs.srv import SetBool
    scale = 40.0
    n = start_node("params/thesis_unbalance.yaml",
                   ["node.real_time_factor:=4.0", "node.publish_rate:=50.0", "node.marker_rate:=10.0",
                    f"node.marker_lateral_scale:={scale}", "stabilizers.clearance:=0.0003",
                    "node.start_paused:=true"])
    markers = ros.collect(MarkerArray, n.topic("shape_markers"), matched=True)
    spans = ros.collect(SpanLateralDisplacement, n.topic("span_lateral_displacement"), matched=True)
    stabs = ros.collect(StabilizerReactions, n.topic("stabilizer_reactions"), matched=True)
    assert ros.call(SetBool, n.topic("pause"), SetBool.Request(data=False)).success
    stamp = lambda m: (m.header.stamp.sec, m.header.stamp.nanosec)  # noqa: E731
    ros.spin_until(lambda: len(markers) >= 20, 30.0, "2 s of shape markers")
    by_stamp = {stamp(m): m for m in spans}
    stab_by_stamp = {stamp(m): m for m in stabs}
    checked = 0
    for arr in markers:
        kinds = {m.ns: m for m in arr.markers}
        assert set(kinds) == {"string", "stabilizers", "contact_forces", "hole_wall"}
        string = kinds["string"]
        assert (string.type, string.action, string.header.frame_id) == (Marker.LINE_STRIP, Marker.ADD, "hole")
        key = stamp(string)
        if key not in by_stamp or key not in stab_by_stamp:
            continue
        checked += 1
        bodies = [(d, x, y) for sp in by_stamp[key].spans for d, x, y in zip(sp.body_depth, sp.x, sp.y)]
        assert len(string.points) == len(bodies) == 30
        for p, (d, x, y) in zip(string.points, bodies):
            assert abs(p.x - x * scale) <= 1e-12 * max(1.0, abs(x * scale))
            assert abs(p.y - y * scale) <= 1e-12 * max(1.0, abs(y * scale))
            # Depth to scale; the axial motion of a body is well under 1 mm.
            assert abs(p.z + d) < 1e-3, (p.z, d)
        reactions = stab_by_stamp[key].stabilizers
        stab = kinds["stabilizers"]
        assert stab.type == Marker.SPHERE_LIST and len(stab.points) == len(stab.colors) == len(reactions)
        lines = kinds["contact_forces"].points
        assert len(lines) == 2 * sum(r.in_contact for r in reactions)
        k = 0
        for p, c, r in zip(stab.points, stab.colors, reactions):
            assert abs(p.z + r.depth) < 1e-3
            assert (c.r > 0.5 and c.g < 0.5) == r.in_contact, (r.depth, r.in_contact, c)
            if r.in_contact:
                a, b = lines[k], lines[k + 1]
                k += 2
                assert (a.x, a.y, a.z) == (p.x, p.y, p.z)
                assert abs((b.x - a.x) - r.fx * 1e-4) < 1e-9 and abs((b.y - a.y) - r.fy * 1e-4) < 1e-9
        wall = kinds["hole_wall"]
        assert wall.type == Marker.LINE_LIST and len(wall.points) == 2 * 24 * len(reactions)
        assert all(abs(math.hypot(p.x, p.y) - 0.0003 * scale) < 1e-9 for p in wall.points)
    assert checked >= 15, checked
    late = [m.stabilizers for m in stabs if m.header.stamp.sec >= 1 and stamp(m) != (1, 0)]
    assert late and all([r.in_contact for r in rs] == [False, False, True] for rs in late)


def test_a_managed_node_walks_the_lifecycle_as_ros2_lifecycle_drives_it(ros, start_node):
    """`drillstring_node --lifecycle` is a managed node: it starts
    unconfigured and still; `ros2 lifecycle set` (ChangeState by label)
    configures it (inactive, still), activates it (the sim runs), deactivates
    it (paused where it was), cleans it up (back to t = 0) and shuts it down
    (finalized). A transition the state does not offer is refused, so is
    resuming or stepping an inactive node; each transition publishes rcl's
    two events."""
    from lifecycle_msgs.msg import State, Transition, TransitionEvent
    from lifecycle_msgs.srv import ChangeState, GetAvailableStates, GetAvailableTransitions, GetState
    from drillstring_sim.srv import StepSimulation
    from std_srvs.srv import SetBool
    from test_node import t
    n = start_node(extra=["--lifecycle"], overrides=["node.real_time_factor:=4.0"])
    own = f"{n.namespace}/drillstring_sim"
    events = ros.collect(TransitionEvent, f"{own}/transition_event", matched=True)
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)

    def state():
        return ros.call(GetState, f"{own}/get_state", GetState.Request()).current_state.id

    def change(label=None, id=0):
        req = ChangeState.Request(transition=Transition(id=id, label=label or ""))
        return ros.call(ChangeState, f"{own}/change_state", req).success

    def offered():
        r = ros.call(GetAvailableTransitions, f"{own}/get_available_transitions", GetAvailableTransitions.Request())
        return sorted((d.transition.id, d.transition.label) for d in r.available_transitions)

    def sim_time():
        return max((t(b.header.stamp) for b in bits), default=0.0)

    assert state() == State.PRIMARY_STATE_UNCONFIGURED
    assert offered() == [(1, "configure"), (5, "shutdown")]
    states = ros.call(GetAvailableStates, f"{own}/get_available_states", GetAvailableStates.Request())
    assert {s.label for s in states.available_states} >= {"unconfigured", "inactive", "active", "finalized"}
    # Not offered yet: refused, the state unchanged.
    assert not change(id=Transition.TRANSITION_ACTIVATE)
    assert state() == State.PRIMARY_STATE_UNCONFIGURED
    assert change("configure")
    assert state() == State.PRIMARY_STATE_INACTIVE
    # Inactive: resuming and stepping are refused, nothing runs.
    r = ros.call(SetBool, n.topic("pause"), SetBool.Request(data=False))
    assert not r.success and "inactive" in r.message, r.message
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=10))
    assert not r.success and "inactive" in r.message, r.message
    assert sim_time() == 0.0
    assert change("activate")
    assert state() == State.PRIMARY_STATE_ACTIVE
    ros.spin_until(lambda: sim_time() >= 0.5, 20.0, "the activated sim to run 0.5 s")
    assert change("deactivate")
    assert state() == State.PRIMARY_STATE_INACTIVE
    # Paused where it was: a later state is at most the one it stopped on.
    held = sim_time()
    deadline = time.monotonic() + 0.5
    ros.spin_until(lambda: time.monotonic() > deadline, 2.0, "half a second")
    stopped = sim_time()
    assert stopped >= held and stopped - held < 0.2, (held, stopped)
    count = len(bits)
    assert change("cleanup")
    assert state() == State.PRIMARY_STATE_UNCONFIGURED
    # Back to t = 0 (the reset publishes that state once).
    ros.spin_until(lambda: len(bits) > count and t(bits[-1].header.stamp) == 0.0, 10.0, "the t = 0 state")
    assert change("shutdown")
    assert state() == State.PRIMARY_STATE_FINALIZED
    assert offered() == []
    ros.spin_until(lambda: len(events) >= 10, 10.0, "two events per transition")
    walk = [(e.start_state.label, e.goal_state.label) for e in events]
    assert walk == [("unconfigured", "configuring"), ("configuring", "inactive"),
                    ("inactive", "activating"), ("activating", "active"),
                    ("active", "deactivating"), ("deactivating", "inactive"),
                    ("inactive", "cleaningup"), ("cleaningup", "unconfigured"),
                    ("unconfigured", "shuttingdown"), ("shuttingdown", "finalized")], walk
    assert n.proc.poll() is None


def test_wall_contact_is_published_per_body_and_drawn_for_rviz(ros, start_node):
    """With well.wall_contact the node publishes `wall_contact`
    (drillstring_sim/WallContacts): one contact per body at its depth, in
    contact exactly when the wall pushes, and only where the body's centre
    is at least its clearance off the axis (0.05 m: the 0.2 m collar in the
    0.3 m hole; the contact's own give is well under a millimetre); the
    totals are the sums. `shape_markers` gains `wall_contacts`, a sphere at
    every body in contact. The collar is kicked onto the wall at mid-span
    and rolls on it (tests/suite/wall_contact.rs)."""
    from visualization_msgs.msg import MarkerArray
    from drillstring_sim.msg import SpanLateralDisplacement, WallContacts
    from std_srvs.srv import SetBool
    n = start_node("params/backward_whirl.yaml",
                   ["node.real_time_factor:=4.0", "node.publish_rate:=50.0", "node.marker_rate:=10.0",
                    "node.start_paused:=true"])
    walls = ros.collect(WallContacts, n.topic("wall_contact"), matched=True)
    spans = ros.collect(SpanLateralDisplacement, n.topic("span_lateral_displacement"), matched=True)
    markers = ros.collect(MarkerArray, n.topic("shape_markers"), matched=True)
    assert ros.call(SetBool, n.topic("pause"), SetBool.Request(data=False)).success
    ros.spin_until(lambda: len(markers) >= 30, 30.0, "3 s of wall contact")
    stamp = lambda m: (m.header.stamp.sec, m.header.stamp.nanosec)  # noqa: E731
    wall_by_stamp = {stamp(m): m for m in walls}
    touching = 0
    for sp in spans:
        w = wall_by_stamp.get(stamp(sp))
        if w is None:
            continue
        bodies = [(d, x, y) for s in sp.spans for d, x, y in zip(s.body_depth, s.x, s.y)]
        assert len(w.contacts) == len(bodies) == 30
        for c, (d, x, y) in zip(w.contacts, bodies):
            assert c.depth == d
            assert c.in_contact == (c.normal_force > 0.0)
            if c.in_contact:
                touching += 1
                assert math.hypot(x, y) > 0.05 - 1e-12, (d, math.hypot(x, y))
                assert math.hypot(x, y) < 0.05 + 1e-3
        assert w.total_friction_torque == pytest.approx(sum(c.friction_torque for c in w.contacts), rel=1e-12, abs=1e-9)
        assert w.total_axial_friction == pytest.approx(sum(c.axial_friction for c in w.contacts), rel=1e-12, abs=1e-9)
    assert touching > 100, touching
    checked = 0
    for arr in markers:
        kinds = {m.ns: m for m in arr.markers}
        assert set(kinds) == {"string", "stabilizers", "contact_forces", "hole_wall", "wall_contacts"}
        w = wall_by_stamp.get(stamp(kinds["string"]))
        if w is None:
            continue
        checked += 1
        assert len(kinds["wall_contacts"].points) == sum(c.in_contact for c in w.contacts)
    assert checked >= 20, checked
